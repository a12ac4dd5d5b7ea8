// Every fragment of a part takes the part's color (sRGB, premultiplied alpha; see part.vert.glsl)
// times its vertex colors where the part has them (a gradient: sRGB, straight alpha, interpolated
// across each triangle as the drawing's gradient is, in sRGB). The framebuffer holds sRGB values and
// blends with (ONE, ONE_MINUS_SRC_ALPHA): translucent parts are composited in sRGB, as a 2D drawing
// program (and the artist's source drawing) does.

flat in vec4 v_color;
in vec4 v_vertex_color;
flat in int v_plain;      // 1: the part has no vertex colors (its color alone, exactly)
out vec4 f_color;

void main() {
    if (v_plain != 0) {
        f_color = v_color;
    } else {
        vec4 c = clamp(v_vertex_color, 0.0, 1.0);
        f_color = v_color * vec4(c.rgb * c.a, c.a);
    }
}
