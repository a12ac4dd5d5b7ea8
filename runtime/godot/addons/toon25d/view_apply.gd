# toon25d: a view (from view_table.gd) applied to an imported character's nodes.
#
# bind() finds the part nodes of an imported character (under its model root, the
# node made from the file's root node), gives every part its own copy of its
# material (so two instances of one character can show different colors), and
# caches the blend-shape properties (a part whose material takes its albedo from
# linear vertex colors also gets its own mesh, them in sRGB: srgb_colors_mesh);
# apply() sets, per part, the node's translation and roll (its transform), its
# visibility (hidden parts are made invisible rather than scaled to 0, which engines
# dislike), its morph weights and its material color, and the root's in-plane roll
# when the file does not bake roll.
#
# Like view_table.gd it has no `extends` and parses in Godot 3 and Godot 4: it
# only uses node API that both engines have under the same names (transform,
# visible, material_override, the "blend_shapes/<name>" properties, Basis,
# Vector3, Color, ArrayMesh's surface arrays). The Godot 3 tests run it on imported files.

const Z_AXIS = Vector3(0.0, 0.0, 1.0)


# The binding of tables to the nodes under model_root, or {"error": "..."}.
# The part nodes are found at tables["part_paths"] (written at import time) or,
# failing that, as children named after the parts.
static func bind(model_root, tables: Dictionary, own_materials: bool) -> Dictionary:
	if model_root == null:
		return {"error": "no model root node"}
	var names: Array = tables["part_names"]
	var counts: Array = tables["target_counts"]
	var paths: Array = tables.get("part_paths", [])
	var parts: Array = []
	var shapes: Array = []
	var set_by_index: Array = []
	var materials: Array = []
	for i in range(names.size()):
		var node = null
		if i < paths.size():
			node = model_root.get_node_or_null(NodePath(str(paths[i])))
		if node == null:
			node = model_root.get_node_or_null(NodePath(str(names[i])))
		if node == null:
			return {
				"error": "part %s: no such node under %s" % [str(names[i]), str(model_root.name)]
			}
		var mesh = node.get("mesh")
		var props: Array = []
		var n_targets: int = int(counts[i])
		if n_targets > 0:
			var have: int = 0
			if mesh != null:
				have = mesh.get_blend_shape_count()
			if have != n_targets:
				var msg: String = "part %s: its mesh has %d blend shapes, the file %d"
				return {"error": msg % [str(names[i]), have, n_targets]}
			for t in range(n_targets):
				props.append("blend_shapes/" + str(mesh.get_blend_shape_name(t)))
		var material = null
		if mesh != null:
			material = node.get("material_override")
			if material == null and mesh.get_surface_count() > 0:
				material = mesh.surface_get_material(0)
			if material != null and typeof(material.get("albedo_color")) != TYPE_COLOR:
				material = null
			if material != null and own_materials:
				material = material.duplicate()
				if (
					material.get("vertex_color_use_as_albedo")
					and not material.get("vertex_color_is_srgb")
					and mesh.surface_get_format(0) & Mesh.ARRAY_FORMAT_COLOR
				):
					node.set("mesh", srgb_colors_mesh(mesh))
					mesh = node.get("mesh")
					material.set("vertex_color_is_srgb", true)
				node.set("material_override", material)
		parts.append(node)
		shapes.append(props)
		set_by_index.append(node.has_method("set_blend_shape_value"))
		materials.append(material)
	return {
		"root": model_root,
		"root_transform": model_root.transform,
		"roll_baked": tables["roll_baked"],
		"parts": parts,
		"shapes": shapes,
		"set_by_index": set_by_index,
		"materials": materials,
	}


# A copy of an imported part mesh with its vertex colors (COLOR_0, linear) in sRGB, for a
# material with vertex_color_is_srgb: Godot's import keeps them linear, which the
# Compatibility renderer (it draws in sRGB) shows as if they were sRGB, too dark; as sRGB
# every renderer shows them right (the others convert them to linear), and the mesh's 8 bits
# a channel band a dark gradient less. Blend shapes (names, mode) and the material stay.
static func srgb_colors_mesh(mesh):
	var arrays: Array = mesh.surface_get_arrays(0)
	var colors = arrays[Mesh.ARRAY_COLOR]
	for v in range(colors.size()):
		var c: Color = colors[v]
		colors[v] = Color(srgb(c.r), srgb(c.g), srgb(c.b), c.a)
	arrays[Mesh.ARRAY_COLOR] = colors
	var out = ArrayMesh.new()
	for t in range(mesh.get_blend_shape_count()):
		out.add_blend_shape(mesh.get_blend_shape_name(t))
	out.blend_shape_mode = mesh.blend_shape_mode
	out.add_surface_from_arrays(
		Mesh.PRIMITIVE_TRIANGLES, arrays, mesh.surface_get_blend_shape_arrays(0)
	)
	out.surface_set_material(0, mesh.surface_get_material(0))
	return out


# sRGB of a linear value in 0..1 (docs/file-format.md's conversion, inverted).
static func srgb(x: float) -> float:
	# (No clamp(): Godot 3's returns a 32-bit float; the vertex colors are 8-bit anyway.)
	if x <= 0.0:
		return 0.0
	if x >= 1.0:
		return 1.0
	return x * 12.92 if x <= 0.0031308 else 1.055 * pow(x, 1.0 / 2.4) - 0.055


# Sets every part from a view (view_table.evaluate's Dictionary).
static func apply(binding: Dictionary, view: Dictionary, colors: bool) -> void:
	if not binding["roll_baked"]:
		var root = binding["root"]
		var rt = binding["root_transform"]
		rt.basis = Basis(Z_AXIS, float(view["root_roll"]) * PI / 180.0) * rt.basis
		root.transform = rt
	var parts: Array = binding["parts"]
	var translation: Array = view["translation"]
	var rolls: Array = view["roll_deg"]
	var visible: Array = view["visible"]
	var weights: Array = view["weights"]
	var color: Array = view["color"]
	for i in range(parts.size()):
		var node = parts[i]
		var p: Array = translation[i]
		var xf = node.transform
		xf.basis = Basis(Z_AXIS, float(rolls[i]) * PI / 180.0)
		xf.origin = Vector3(p[0], p[1], p[2])
		node.transform = xf
		node.visible = visible[i]
		var w: Array = weights[i]
		if binding["set_by_index"][i]:
			for t in range(w.size()):
				node.set_blend_shape_value(t, w[t])
		else:
			var props: Array = binding["shapes"][i]
			for t in range(w.size()):
				node.set(props[t], w[t])
		var material = binding["materials"][i]
		if colors and material != null:
			var c: Array = color[i]
			# Godot materials take sRGB albedo (the importer converts the file's linear factor).
			material.albedo_color = Color(c[0], c[1], c[2], c[3])
