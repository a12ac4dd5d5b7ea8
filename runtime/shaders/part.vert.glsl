// The toon25d part vertex shader: morph, place and color one vertex of one part.
//
// The uniform block Parts holds this frame's part values (file_format/part_table.py layout),
// PART_VEC4S vec4s per part: [0] = (x, y, z, cos roll), [1] = (sin roll, r, g, b),
// [2] = (alpha, w0, w1, w2), then 4 weights per vec4. Colors are the file's sRGB color
// table, blended. The framebuffer is sRGB-encoded without GL's conversion, so the table's sRGB
// goes out as it is: decoding it to the linear material factor and encoding that for the
// framebuffer would cancel (up to rounding), so neither is done.
// u_deltas holds every part's morph target deltas, two targets per RGBA32F texel
// (runtime/gpu_layout.py layout). PART_COUNT, PART_VEC4S and DELTA_WIDTH are defined by
// the renderer when it compiles this shader.

in vec2 a_rest;
in ivec4 a_info;          // part, first delta texel, target pairs, stride (part's vertex count)
in vec4 a_color;          // the vertex's color (COLOR_0 as sRGB, straight alpha); white without one
in int a_plain;           // 1 where the part has no vertex colors

layout(std140) uniform Parts {
    vec4 u_parts[PART_COUNT * PART_VEC4S];
};
uniform sampler2D u_deltas;
uniform mat4 u_mvp;       // projection * view * root (root: the in-plane roll)

flat out vec4 v_color;    // the part's output color: sRGB, premultiplied alpha
out vec4 v_vertex_color;  // times this (straight alpha), interpolated, unless v_plain
flat out int v_plain;

void main() {
    int base = a_info.x * PART_VEC4S;
    vec4 t0 = u_parts[base];
    vec4 t1 = u_parts[base + 1];
    vec4 t2 = u_parts[base + 2];
    vec2 shape = a_rest;
    int texel = a_info.y;
    for (int g = 0; g < a_info.z; ++g) {       // targets 2g and 2g + 1: weights 9 + 2g, 10 + 2g
        int c = 9 + 2 * g;
        float wa = u_parts[base + (c >> 2)][c & 3];
        float wb = u_parts[base + ((c + 1) >> 2)][(c + 1) & 3];
        vec4 d = texelFetch(u_deltas, ivec2(texel % DELTA_WIDTH, texel / DELTA_WIDTH), 0);
        shape += wa * d.xy + wb * d.zw;
        texel += a_info.w;
    }
    vec2 cs = vec2(t0.w, t1.x);
    float len2 = dot(cs, cs);
    cs = len2 > 0.0 ? cs * inversesqrt(len2) : vec2(1.0, 0.0);   // the roll, blended on the circle
    vec2 placed = t0.xy + vec2(cs.x * shape.x - cs.y * shape.y, cs.y * shape.x + cs.x * shape.y);
    gl_Position = u_mvp * vec4(placed, t0.z, 1.0);
    // Unlit: the color (sRGB, straight alpha), premultiplied. Flat per part, so it is done
    // here rather than per fragment.
    float alpha = clamp(t2.x, 0.0, 1.0);
    v_color = vec4(clamp(t1.yzw, 0.0, 1.0) * alpha, alpha);
    // glTF multiplies the material's color by COLOR_0 in linear light; here both are sRGB and the
    // product is taken there, which is the same where the part's color is white (a gradient part's).
    v_vertex_color = a_color;
    v_plain = a_plain;
}
