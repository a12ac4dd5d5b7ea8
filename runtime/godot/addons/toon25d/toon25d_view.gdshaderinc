// toon25d's GPU renderer: the view tables blended in the vertex shader (Godot 4).
//
// One mesh holds every part (Toon25DData's mesh_* arrays): UV = (part, first delta texel),
// UV2 = (the part's first table texel in a record, its morph target count), COLOR = the
// vertex's COLOR_0 (as sRGB; white for a part without one). Per vertex:
// the cells of the view (limited: the nearest; smooth: the 4 or 8 multilinear neighbours),
// the two poses around the time, the blend of the part's table entries (translation,
// weights and color linearly, the roll on the circle), the morph, the roll and the place;
// the fragment's color is the blended table color times the vertex color (COLOR_0).
// The same rules as view_table.gd (docs/file-format.md sections 2, 3 and 5), in float32.
//
// The CPU sets `view` once per frame (Toon25DCharacter: canonical yaw, pitch, roll and the
// pose time, already wrapped into the timeline); everything else is the file's, set once.

#define MAX_TARGETS 64
// At or over this alpha a part is drawn opaque (the Python and web renderers' threshold).
#define OPAQUE_ALPHA (1.0 - 0.5 / 255.0)

uniform highp sampler2D tables : filter_nearest;   // RGBA32F, Toon25DData.gpu_table
uniform highp sampler2D deltas : filter_nearest;   // RGBA32F, Toon25DData.mesh_deltas
uniform highp sampler2D values : filter_nearest;   // RGBA32F, 4 a texel: refined axes, coarse nodes, pose times
uniform int texture_width = 4096;
uniform vec4 view = vec4(0.0);                     // yaw, pitch, roll (degrees), pose time
uniform bool smooth_mode = true;
uniform vec3 axis_start;
uniform vec3 axis_step;
// Integers as floats: Godot 4.6's web build did not pass ivec3 uniforms (measured).
uniform vec3 axis_count_f;
uniform vec3 axis_wrap_f;
uniform vec3 values_at_f = vec3(-1.0);  // a refined axis's first value in `values`, or -1
uniform vec3 coarse_at_f = vec3(-1.0);  // its coarse nodes' cells in `values`
uniform vec3 coarse_count_f = vec3(0.0);
uniform bool roll_baked = false;
uniform int cell_count;
uniform int record;                     // texels per (pose, cell) record
uniform float hidden_alpha;
uniform int pose_count = 1;
uniform int pose_times_at = 0;
uniform float pose_span = 0.0;          // loop: first time + duration - last time; else 0
uniform bool pose_loop = false;
uniform mat3 root_basis = mat3(1.0);
uniform vec3 root_origin = vec3(0.0);

varying flat vec4 v_color;

vec4 fetch(sampler2D tex, int i) {
	return texelFetch(tex, ivec2(i % texture_width, i / texture_width), 0);
}

float value_at(int i) {
	int texel = i / 4;
	return texelFetch(values, ivec2(texel % texture_width, texel / texture_width), 0)[i % 4];
}

int axis_count_of(int a) { return int(axis_count_f[a] + 0.5); }
bool axis_wraps(int a) { return axis_wrap_f[a] > 0.5; }
int values_at_of(int a) { return int(floor(values_at_f[a] + 0.5)); }

float axis_angle(int a, int i) {
	return values_at_of(a) >= 0 ? value_at(values_at_of(a) + i) : axis_start[a] + float(i) * axis_step[a];
}

// The last i with values[i] <= x on a refined axis (values[0] <= x).
int last_at_or_below(int a, float x) {
	int lo = 0;
	int hi = axis_count_of(a);
	for (int it = 0; it < 32 && lo < hi; it++) {
		int mid = (lo + hi) / 2;
		if (x < value_at(values_at_of(a) + mid)) { hi = mid; } else { lo = mid + 1; }
	}
	return lo - 1;
}

// Limited mode: the nearest cell (ties go up); on a refined axis the nearest coarse node's.
int axis_nearest(int a, float angle) {
	int n = axis_count_of(a);
	int i = int(floor((angle - axis_start[a]) / axis_step[a] + 0.5));
	if (values_at_of(a) >= 0) {
		int m = int(coarse_count_f[a] + 0.5);
		i = axis_wraps(a) ? ((i % m) + m) % m : clamp(i, 0, m - 1);
		return int(value_at(int(coarse_at_f[a] + 0.5) + i) + 0.5);
	}
	return axis_wraps(a) ? ((i % n) + n) % n : clamp(i, 0, n - 1);
}

// Smooth mode: the two cells around the angle, i0 and i1, with weights 1 - t and t, as
// vec3(i0, i1, t) (Godot's shader compiler does not take array elements as out arguments).
vec3 axis_neighbours(int a, float angle) {
	int n = axis_count_of(a);
	int i0;
	int i1;
	float t;
	if (values_at_of(a) >= 0) {
		float start = axis_start[a];
		if (axis_wraps(a)) {
			float x = start + mod(angle - start, 360.0);
			i0 = clamp(last_at_or_below(a, x), 0, n - 1);
			float v0 = axis_angle(a, i0);
			float v1 = i0 + 1 < n ? axis_angle(a, i0 + 1) : start + 360.0;
			t = (x - v0) / (v1 - v0);
			i1 = (i0 + 1) % n;
			return vec3(float(i0), float(i1), t);
		}
		if (angle <= axis_angle(a, 0)) { return vec3(0.0, 0.0, 0.0); }
		if (angle >= axis_angle(a, n - 1)) { return vec3(float(n - 1), float(n - 1), 0.0); }
		i0 = last_at_or_below(a, angle);
		float v0 = axis_angle(a, i0);
		t = (angle - v0) / (axis_angle(a, i0 + 1) - v0);
		i1 = i0 + 1;
		return vec3(float(i0), float(i1), t);
	}
	float f = (angle - axis_start[a]) / axis_step[a];
	int j = int(floor(f));
	t = f - float(j);
	if (axis_wraps(a)) {
		i0 = ((j % n) + n) % n;
		i1 = (i0 + 1) % n;
		return vec3(float(i0), float(i1), t);
	}
	if (j < 0) { return vec3(0.0, 0.0, 0.0); }
	if (j >= n - 1) { return vec3(float(n - 1), float(n - 1), 0.0); }
	return vec3(float(j), float(j + 1), t);
}

vec3 srgb_to_linear(vec3 c) {
	c = clamp(c, 0.0, 1.0);
	return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c));
}

vec3 linear_to_srgb(vec3 c) {
	c = clamp(c, 0.0, 1.0);
	return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

// The albedo of a part's fragment: its table color (sRGB) times its vertex color, as glTF's
// base color factor times COLOR_0 (linear). The mesh holds COLOR_0 in sRGB (gpu_character.gd:
// 8 bits a channel), interpolated as sRGB; white where the part has none, which keeps the
// table's color exactly. The Compatibility renderer draws in sRGB, the others in linear.
vec3 part_albedo(vec3 table_srgb, vec3 vertex_srgb) {
	bool white = all(greaterThanEqual(vertex_srgb, vec3(1.0)));
	vec3 lit = srgb_to_linear(table_srgb) * (white ? vec3(1.0) : srgb_to_linear(vertex_srgb));
	if (!OUTPUT_IS_SRGB) { return lit; }
	return white ? clamp(table_srgb, 0.0, 1.0) : linear_to_srgb(lit);
}

// The part's placed vertex (character space) and its color, blended over cells and poses.
void blend_vertex(vec2 rest, int part_at, int delta_at, int targets, out vec3 placed, out vec4 color) {
	// The cells: per axis two neighbours (smooth) or one (limited, weight 1).
	int ci[6];
	float cw[6];
	for (int a = 0; a < 3; a++) {
		float angle = a == 0 ? view.x : (a == 1 ? view.y : (roll_baked ? view.z : 0.0));
		if (smooth_mode) {
			vec3 nb = axis_neighbours(a, angle);
			ci[2 * a] = int(nb.x + 0.5);
			ci[2 * a + 1] = int(nb.y + 0.5);
			cw[2 * a] = 1.0 - nb.z;
			cw[2 * a + 1] = nb.z;
		} else {
			ci[2 * a] = axis_nearest(a, angle);
			ci[2 * a + 1] = ci[2 * a];
			cw[2 * a] = 1.0;
			cw[2 * a + 1] = 0.0;
		}
	}
	// The poses around the time (view.w: seconds, wrapped into the loop by the CPU).
	int p0 = 0;
	int p1 = 0;
	float u = 0.0;
	if (pose_count > 1) {
		float first = value_at(pose_times_at);
		float last = value_at(pose_times_at + pose_count - 1);
		float time = view.w;
		if (pose_loop && time >= last) {
			p0 = pose_count - 1;
			p1 = 0;
			u = pose_span > 0.0 ? (time - last) / pose_span : 0.0;
		} else if (time <= first) {
			p0 = 0; p1 = 0;
		} else if (time >= last) {
			p0 = pose_count - 1; p1 = p0;
		} else {
			for (int p = 0; p + 1 < pose_count; p++) {
				if (value_at(pose_times_at + p + 1) <= time) { p0 = p + 1; }
			}
			p1 = p0 + 1;
			u = (time - value_at(pose_times_at + p0)) / (value_at(pose_times_at + p1) - value_at(pose_times_at + p0));
		}
	}
	float w[MAX_TARGETS];
	for (int t = 0; t < targets; t++) { w[t] = 0.0; }
	vec3 tr = vec3(0.0);
	vec2 rv = vec2(0.0);
	color = vec4(0.0);
	int n_pitch = axis_count_of(1);
	int n_roll = axis_count_of(2);
	for (int q = 0; q < 2; q++) {
		float share = q == 0 ? 1.0 - u : u;
		if (share == 0.0) { continue; }
		int pose = q == 0 ? p0 : p1;
		for (int c = 0; c < 8; c++) {
			int iy = c >> 2;
			int ip = (c >> 1) & 1;
			int ir = c & 1;
			float a = share * cw[iy] * cw[2 + ip] * cw[4 + ir];
			if (a == 0.0) { continue; }
			int k = (ci[iy] * n_pitch + ci[2 + ip]) * n_roll + ci[4 + ir];
			int at = (pose * cell_count + k) * record + part_at;
			vec4 place = fetch(tables, at);
			tr += a * place.xyz;
			rv += a * vec2(cos(place.w), sin(place.w));
			color += a * fetch(tables, at + 1);
			for (int g = 0; 4 * g < targets; g++) {
				vec4 wg = fetch(tables, at + 2 + g);
				for (int e = 0; e < 4 && 4 * g + e < targets; e++) { w[4 * g + e] += a * wg[e]; }
			}
		}
	}
	vec2 shape = rest;
	for (int g = 0; 2 * g < targets; g++) {
		vec4 d = fetch(deltas, delta_at + g);
		shape += w[2 * g] * d.xy;
		if (2 * g + 1 < targets) { shape += w[2 * g + 1] * d.zw; }
	}
	float len2 = dot(rv, rv);
	vec2 cs = len2 > 0.0 ? rv * inversesqrt(len2) : vec2(1.0, 0.0);
	vec3 p = vec3(tr.xy + vec2(cs.x * shape.x - cs.y * shape.y, cs.y * shape.x + cs.x * shape.y), tr.z);
	p = root_basis * p;
	if (!roll_baked) {
		// The in-plane roll turns the root (limited mode: snapped to the roll axis's step).
		float r = smooth_mode ? view.z : floor(view.z / axis_step[2] + 0.5) * axis_step[2];
		float rr = radians(r);
		p.xy = vec2(cos(rr) * p.x - sin(rr) * p.y, sin(rr) * p.x + cos(rr) * p.y);
	}
	placed = root_origin + p;
}
