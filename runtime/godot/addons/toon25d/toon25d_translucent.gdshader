// toon25d's GPU renderer, translucent pass: the parts that blend (alphaMode BLEND) while
// their alpha is between the file's hiddenAlpha and opaque, blended over what is drawn,
// in part order. See toon25d_view.gdshaderinc.
shader_type spatial;
render_mode unshaded, cull_disabled, shadows_disabled, depth_draw_never;

#include "res://addons/toon25d/toon25d_view.gdshaderinc"

void vertex() {
	vec3 placed;
	vec4 color;
	blend_vertex(VERTEX.xy, int(UV2.x + 0.5), int(UV.y + 0.5), int(UV2.y + 0.5), placed, color);
	bool drawn = color.a > hidden_alpha && color.a < OPAQUE_ALPHA;
	VERTEX = drawn ? placed : vec3(0.0);
	v_color = color;
}

void fragment() {
	ALBEDO = part_albedo(v_color.rgb, COLOR.rgb);
	ALPHA = clamp(v_color.a, 0.0, 1.0) * clamp(COLOR.a, 0.0, 1.0);
}
