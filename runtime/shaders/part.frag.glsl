// Every fragment of a part takes the part's color: sRGB, premultiplied alpha (see
// part.vert.glsl). The framebuffer holds sRGB values and blends with (ONE, ONE_MINUS_SRC_ALPHA):
// translucent parts are composited in sRGB, as a 2D drawing program (and the artist's source
// drawing) does.

flat in vec4 v_color;
out vec4 f_color;

void main() {
    f_color = v_color;
}
