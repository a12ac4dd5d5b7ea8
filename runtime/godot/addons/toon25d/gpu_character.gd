# toon25d's GPU renderer: one mesh and two materials per character, the view tables
# blended in the vertex shader (toon25d_view.gdshaderinc), Godot 4.
#
# Why: the NODES renderer sets every part's node, morph weights and material from
# GDScript, about 48 us per part per frame in Godot 4.6's web build (1.3 ms for a
# 27-part character). Here the CPU sets one vec4 per material per frame (the view's
# angles and the pose time; the mode only when it changes) and the GPU does the rest: a
# character costs its angles, its billboard and two uniform writes, about 15-25 us in
# crowds of 10 to 300 (benchmarks/bench_godot.py).
#
# shared(data) builds, once per Toon25DData, what every instance of that character
# shares: the textures (tables, deltas, refined axes and pose times), the mesh (surface
# 0: every part, opaque pass; surface 1: the parts that blend, translucent pass) and the
# two base materials. instance(data) makes a MeshInstance3D with its own two materials
# (sharing the textures), so that instances can show different views.

const OPAQUE_SHADER = preload("toon25d_opaque.gdshader")
const TRANSLUCENT_SHADER = preload("toon25d_translucent.gdshader")
const WIDTH = 4096


# A MeshInstance3D playing data, with its own materials (surface 0 opaque, 1 translucent).
static func instance(data) -> MeshInstance3D:
	var shared: Dictionary = shared_resources(data)
	var mi := MeshInstance3D.new()
	mi.name = "Toon25DGPU"
	mi.mesh = shared["mesh"]
	mi.custom_aabb = data.bounds
	mi.cast_shadow = GeometryInstance3D.SHADOW_CASTING_SETTING_OFF
	for s in range(mi.mesh.get_surface_count()):
		mi.set_surface_override_material(s, shared["materials"][s].duplicate())
	return mi


# The resources every instance of data shares (built on first use, kept on data).
static func shared_resources(data) -> Dictionary:
	if not data.gpu_cache.is_empty():
		return data.gpu_cache
	var tables_tex: ImageTexture = _float_texture(data.gpu_table, Image.FORMAT_RGBAF, 4)
	var deltas_tex: ImageTexture = _float_texture(data.mesh_deltas, Image.FORMAT_RGBAF, 4)
	# One float list (4 a texel): the refined axes' values, their coarse nodes' cells, the pose times.
	var values := PackedFloat32Array()
	var values_at := Vector3(-1, -1, -1)
	var coarse_at := Vector3(-1, -1, -1)
	var coarse_count := Vector3(0, 0, 0)
	for a in range(3):
		if data.axis_values[a].size() > 0:
			values_at[a] = values.size()
			# (PackedFloat32Array(a PackedFloat64Array) is empty in Godot 4.6: copy by value.)
			for v in data.axis_values[a]:
				values.append(v)
			coarse_at[a] = values.size()
			coarse_count[a] = data.axis_coarse[a].size()
			for c in data.axis_coarse[a]:
				values.append(float(c))
	var pose_times_at: int = values.size()
	for t in data.pose_times:
		values.append(t)
	var values_tex: ImageTexture = _float_texture(values, Image.FORMAT_RGBAF, 4)
	var n_poses: int = data.pose_times.size()
	var span: float = 0.0
	if data.loop and data.duration > 0.0 and n_poses > 1:
		span = data.pose_times[0] + data.duration - data.pose_times[n_poses - 1]
	var params: Dictionary = {
		"tables": tables_tex,
		"deltas": deltas_tex,
		"values": values_tex,
		"texture_width": WIDTH,
		"axis_start": Vector3(data.axis_start[0], data.axis_start[1], data.axis_start[2]),
		"axis_step": Vector3(data.axis_step[0], data.axis_step[1], data.axis_step[2]),
		"axis_count_f": Vector3(data.axis_count[0], data.axis_count[1], data.axis_count[2]),
		"axis_wrap_f": Vector3(data.axis_wrap[0], data.axis_wrap[1], data.axis_wrap[2]),
		"values_at_f": values_at,
		"coarse_at_f": coarse_at,
		"coarse_count_f": coarse_count,
		"roll_baked": data.roll_baked,
		"cell_count": data.cell_count,
		"record": data.gpu_record,
		"hidden_alpha": data.hidden_alpha,
		"pose_count": n_poses,
		"pose_times_at": pose_times_at,
		"pose_span": span,
		"pose_loop": data.loop and data.duration > 0.0,
		"root_basis": data.root_transform.basis,
		"root_origin": data.root_transform.origin,
	}
	var materials: Array = []
	for shader in [OPAQUE_SHADER, TRANSLUCENT_SHADER]:
		var m := ShaderMaterial.new()
		m.shader = shader
		for key in params:
			m.set_shader_parameter(key, params[key])
		materials.append(m)
	data.gpu_cache = {"mesh": _mesh(data), "materials": materials}
	return data.gpu_cache


# Surface 0: every part's triangles; surface 1: the blending parts' (empty: no surface).
static func _mesh(data) -> ArrayMesh:
	var n: int = data.mesh_rest.size()
	var vertices := PackedVector3Array()
	var uv := PackedVector2Array()
	var uv2 := PackedVector2Array()
	vertices.resize(n)
	uv.resize(n)
	uv2.resize(n)
	for v in range(n):
		var part: int = data.mesh_info[4 * v]
		vertices[v] = Vector3(data.mesh_rest[v].x, data.mesh_rest[v].y, 0.0)
		uv[v] = Vector2(part, data.mesh_info[4 * v + 1])
		uv2[v] = Vector2(data.gpu_part_offset[part], data.mesh_info[4 * v + 2])
	# The vertex colors (COLOR_0; white where a part has none) in sRGB: a mesh keeps 8 bits a
	# channel, which in linear would band a dark gradient by several levels. Data saved by an
	# older addon has none: the shaders then see white.
	var colors := PackedColorArray()
	if data.mesh_colors.size() == n:
		colors.resize(n)
		for v in range(n):
			colors[v] = data.mesh_colors[v].linear_to_srgb()
	var blending := PackedInt32Array()
	var idx: PackedInt32Array = data.mesh_indices
	for f in range(0, idx.size(), 3):
		if data.part_blends[data.mesh_info[4 * idx[f]]] != 0:
			blending.append_array(idx.slice(f, f + 3))
	var mesh := ArrayMesh.new()
	for indices in [idx, blending]:
		if indices.is_empty():
			continue
		var arrays: Array = []
		arrays.resize(Mesh.ARRAY_MAX)
		arrays[Mesh.ARRAY_VERTEX] = vertices
		arrays[Mesh.ARRAY_TEX_UV] = uv
		arrays[Mesh.ARRAY_TEX_UV2] = uv2
		if colors.size() == n:
			arrays[Mesh.ARRAY_COLOR] = colors
		arrays[Mesh.ARRAY_INDEX] = indices
		mesh.add_surface_from_arrays(Mesh.PRIMITIVE_TRIANGLES, arrays)
	return mesh


# A float texture WIDTH texels wide holding values (channels floats a texel), zero-padded.
static func _float_texture(values: PackedFloat32Array, format: int, channels: int) -> ImageTexture:
	var texels: int = maxi(1, (values.size() + channels - 1) / channels)
	var rows: int = (texels + WIDTH - 1) / WIDTH
	var padded: PackedFloat32Array = values.duplicate()
	padded.resize(rows * WIDTH * channels)
	var image := Image.create_from_data(WIDTH, rows, false, format, padded.to_byte_array())
	return ImageTexture.create_from_image(image)
