// The benchmark's static baseline: the same triangles, already placed and colored on the
// CPU (sRGB, premultiplied), with no morphing and no table look-ups.

in vec3 a_position;       // x, y in the root frame, layer z
in vec4 a_color;

uniform mat4 u_mvp;

flat out vec4 v_color;
out vec4 v_vertex_color;  // (part.frag.glsl's inputs: no vertex colors here)
flat out int v_plain;

void main() {
    gl_Position = u_mvp * vec4(a_position, 1.0);
    v_color = a_color;
    v_vertex_color = vec4(1.0);
    v_plain = 1;
}
