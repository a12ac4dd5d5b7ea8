// The benchmark's static baseline: the same triangles, already placed and colored on the
// CPU (sRGB, premultiplied), with no morphing and no table look-ups.

in vec3 a_position;       // x, y in the root frame, layer z
in vec4 a_color;

uniform mat4 u_mvp;

flat out vec4 v_color;

void main() {
    gl_Position = u_mvp * vec4(a_position, 1.0);
    v_color = a_color;
}
