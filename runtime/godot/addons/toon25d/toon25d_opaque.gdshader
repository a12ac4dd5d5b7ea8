// toon25d's GPU renderer, opaque pass: the parts at full alpha, depth-tested and
// depth-written (the layer z orders them). See toon25d_view.gdshaderinc.
shader_type spatial;
render_mode unshaded, cull_disabled, shadows_disabled;

#include "res://addons/toon25d/toon25d_view.gdshaderinc"

void vertex() {
	vec3 placed;
	vec4 color;
	blend_vertex(VERTEX.xy, int(UV2.x + 0.5), int(UV.y + 0.5), int(UV2.y + 0.5), placed, color);
	bool drawn = color.a > hidden_alpha && color.a >= OPAQUE_ALPHA;
	// A part not drawn in this pass collapses to one point: its triangles cover nothing.
	VERTEX = drawn ? placed : vec3(0.0);
	v_color = color;
}

void fragment() {
	ALBEDO = part_albedo(v_color.rgb, COLOR.rgb);
}
