extends Node3D
# Godot 4.6 engine check for the toon25d addon (run by tests/test_godot4_engine.py in the
# official web build, from a PCK the test writes with this script as the main scene).
#
# The job (res://job.json) lists .glb files (res://NAME.glb) and views. Per file:
#   1. the import extension: GLTFDocument.append_from_buffer + generate_scene with the
#      addon's GLTFDocumentExtension registered; the Toon25DData it stores on the model root;
#   2. a Toon25DCharacter with renderer NODES on the imported scene, and one loaded at run
#      time with load_glb(bytes), played at every view (angles given, use_camera off,
#      MANUAL updates): the view it computed and what its part nodes hold afterwards;
#   3. the same file with renderer GPU: which renderer plays, and compute_view() at the views.
# Then the job's camera placements (a real Camera3D and the character node placed and turned:
# the angles the node computes, its billboard, its signals), and its hostile files (each file's
# bytes through Toon25DData.from_bytes and load_glb: what they say; the game goes on).
# One line "TOON25D_JSON {...}" per file, camera and hostile file (floats at full precision),
# then "TOON25D_DONE".
# Nothing is compared here: the Python test compares against toon25d.runtime.

const Extension = preload("res://addons/toon25d/toon25d_gltf_extension.gd")
const CharacterScript = preload("res://addons/toon25d/toon25d_character.gd")
const ViewTable = preload("res://addons/toon25d/view_table.gd")
const DataScript = preload("res://addons/toon25d/toon25d_data.gd")


func _ready() -> void:
	var job: Dictionary = JSON.parse_string(FileAccess.get_file_as_string("res://job.json"))
	GLTFDocument.register_gltf_document_extension(Extension.new())
	# A frame between items: the page's JavaScript gets the thread back (the test polls it).
	for f in job["files"]:
		var result: Dictionary = _check_file(f)
		print("TOON25D_JSON ", JSON.stringify(result, "", false, true))
		await get_tree().process_frame
	for placement in job.get("cameras", []):
		print("TOON25D_JSON ", JSON.stringify(_check_camera(job["camera_file"], placement), "", false, true))
		await get_tree().process_frame
	if job.has("pair_file"):
		print("TOON25D_JSON ", JSON.stringify(_check_pair(job["pair_file"], job["pair_views"]), "", false, true))
		print("TOON25D_JSON ", JSON.stringify(await _check_modes(job["pair_file"]), "", false, true))
	for h in job.get("hostile", []):
		print("TOON25D_JSON ", JSON.stringify(_check_hostile(h), "", false, true))
		await get_tree().process_frame
	print("TOON25D_DONE")


# A camera at eye looking at origin (with up), the character at origin turned by angle
# degrees about axis, use_camera and billboard on: what the node computes and shows.
func _check_camera(res: String, pl: Dictionary) -> Dictionary:
	var cam := Camera3D.new()
	add_child(cam)
	var origin := _vec(pl["origin"])
	cam.look_at_from_position(_vec(pl["eye"]), origin, _vec(pl["up"]))
	cam.current = true
	var out: Dictionary = {"camera": true}
	for renderer in [Toon25DCharacter.Renderer.GPU, Toon25DCharacter.Renderer.NODES]:
		var c: Toon25DCharacter = CharacterScript.new()
		c.renderer = renderer
		c.update_mode = Toon25DCharacter.UpdateMode.MANUAL
		c.pose_playing = false
		var counts: Array = [0, 0]
		c.view_computed.connect(func(_v): counts[0] += 1)
		c.view_applied.connect(func(_v): counts[1] += 1)
		c.load_glb(res)
		add_child(c)
		c.global_transform = Transform3D(
			Basis(_vec(pl["axis"]).normalized(), deg_to_rad(float(pl["angle"]))), origin
		)
		c.advance(0.0)
		# What is drawn: the GPU mesh (GPU) or the imported scene (NODES) faces the camera.
		var drawn: Node3D = c.gpu_mesh if c.gpu_mesh != null else c.character
		var b: Basis = drawn.global_transform.basis
		var key: String = "gpu" if renderer == Toon25DCharacter.Renderer.GPU else "nodes"
		out[key] = {
			"angles": [c.yaw, c.pitch, c.roll],
			"node_basis": _basis(c.global_transform.basis),
			"camera_basis": _basis(cam.global_transform.basis),
			"billboard_basis": _basis(b),
			"signals": counts,
			"renderer": c.active_renderer,
		}
		remove_child(c)
		c.free()
	remove_child(cam)
	cam.free()
	return out


# Two instances of one character at two views, with both renderers: each shows its own colors
# (NODES: its own material copies; GPU: its own two materials, with its own view).
func _check_pair(res: String, views: Array) -> Dictionary:
	var out: Dictionary = {"pair": true}
	for renderer in [Toon25DCharacter.Renderer.GPU, Toon25DCharacter.Renderer.NODES]:
		var got: Array = []
		var chars: Array = []
		for v in views:
			var c: Toon25DCharacter = _character(renderer)
			c.load_glb(res)
			add_child(c)
			chars.append(c)
		for i in range(views.size()):
			var c: Toon25DCharacter = chars[i]
			c.yaw = views[i][0]
			c.pitch = views[i][1]
			c.roll = views[i][2]
			c.update_view()
		for c in chars:
			var entry: Dictionary = {"computed": c.compute_view()["color"]}
			if c.gpu_mesh != null:
				var mats: Array = []
				for s in range(c.gpu_mesh.mesh.get_surface_count()):
					var m: ShaderMaterial = c.gpu_mesh.get_surface_override_material(s)
					var v: Vector4 = m.get_shader_parameter("view")
					mats.append({"id": m.get_instance_id(), "view": [v.x, v.y, v.z, v.w]})
				entry["materials"] = mats
			else:
				var albedo: Array = []
				var ids: Array = []
				for i in range(c.data.part_count()):
					var node: MeshInstance3D = c.model_root.get_node(NodePath(c.data.part_paths[i]))
					var m: BaseMaterial3D = node.material_override
					albedo.append([m.albedo_color.r, m.albedo_color.g, m.albedo_color.b, m.albedo_color.a])
					ids.append(m.get_instance_id())
				entry["albedo"] = albedo
				entry["material_ids"] = ids
			got.append(entry)
		for c in chars:
			remove_child(c)
			c.free()
		out["gpu" if renderer == Toon25DCharacter.Renderer.GPU else "nodes"] = got
	return out


# The update modes: PROCESS and PHYSICS advance the pose time and update by themselves over a few
# frames, MANUAL does nothing until advance(); pose_playing off stops the time.
func _check_modes(res: String) -> Dictionary:
	var out: Dictionary = {"modes": true}
	var cases: Array = [
		["process", Toon25DCharacter.UpdateMode.PROCESS, true],
		["physics", Toon25DCharacter.UpdateMode.PHYSICS, true],
		["manual", Toon25DCharacter.UpdateMode.MANUAL, true],
		["paused", Toon25DCharacter.UpdateMode.PROCESS, false],
	]
	var chars: Array = []
	for case in cases:
		var c: Toon25DCharacter = CharacterScript.new()
		c.update_mode = case[1]
		c.pose_playing = case[2]
		c.use_camera = false
		c.load_glb(res)
		var counts: Array = [0]
		c.view_applied.connect(func(_v): counts[0] += 1)
		add_child(c)
		chars.append([case[0], c, counts])
	for i in range(10):
		await get_tree().physics_frame
		await get_tree().process_frame
	for entry in chars:
		var c: Toon25DCharacter = entry[1]
		out[entry[0]] = {"pose_time": c.pose_time, "updates": entry[2][0]}
		c.advance(0.25)
		out[entry[0]]["after_advance"] = c.pose_time
		remove_child(c)
		c.free()
	return out


func _check_hostile(h: Dictionary) -> Dictionary:
	var bytes: PackedByteArray = FileAccess.get_file_as_bytes(h["res"])
	var got: Variant = DataScript.from_bytes(bytes)
	var c: Toon25DCharacter = CharacterScript.new()
	c.update_mode = Toon25DCharacter.UpdateMode.MANUAL
	var err: Error = c.load_glb(bytes)
	add_child(c)
	var out: Dictionary = {
		"hostile": h["name"],
		"refused": got is String,
		"message": got if got is String else "",
		"load_glb": err,
		"load_error": c.get_load_error(),
		"ready": c.is_ready_to_play(),
	}
	remove_child(c)
	c.free()
	return out


func _vec(a: Array) -> Vector3:
	return Vector3(float(a[0]), float(a[1]), float(a[2]))


# Columns (the axes), as rows of a list: [[x], [y], [z]].
func _basis(b: Basis) -> Array:
	return [[b.x.x, b.x.y, b.x.z], [b.y.x, b.y.y, b.y.z], [b.z.x, b.z.y, b.z.z]]


func _import(bytes: PackedByteArray) -> Node3D:
	var doc := GLTFDocument.new()
	var state := GLTFState.new()
	if doc.append_from_buffer(bytes, "", state) != OK:
		return null
	return doc.generate_scene(state) as Node3D


func _check_file(f: Dictionary) -> Dictionary:
	var out: Dictionary = {"name": f["name"]}
	var bytes: PackedByteArray = FileAccess.get_file_as_bytes(f["res"])
	var scene: Node3D = _import(bytes)
	if scene == null:
		out["error"] = "import failed"
		return out
	var nodes_char: Toon25DCharacter = _character(Toon25DCharacter.Renderer.NODES)
	nodes_char.add_child(scene)
	add_child(nodes_char)
	out["nodes_renderer"] = nodes_char.active_renderer
	out["meta_is_data"] = nodes_char.data != null
	out["part_paths"] = Array(nodes_char.data.part_paths)
	_play(nodes_char, f, "views", true)
	# Run-time loading: the same file's bytes, no editor import.
	var loaded: Toon25DCharacter = _character(Toon25DCharacter.Renderer.NODES)
	out["load_glb"] = loaded.load_glb(bytes)
	add_child(loaded)
	_play(loaded, f, "loaded_views", true)
	var gpu_char: Toon25DCharacter = _character(Toon25DCharacter.Renderer.GPU)
	gpu_char.add_child(_import(bytes))
	add_child(gpu_char)
	out["gpu_renderer"] = gpu_char.active_renderer
	_play(gpu_char, f, "gpu_views", false)
	for c in [nodes_char, loaded, gpu_char]:
		remove_child(c)
		c.free()
	return out


func _character(renderer: int) -> Toon25DCharacter:
	var c: Toon25DCharacter = CharacterScript.new()
	c.renderer = renderer
	c.use_camera = false
	c.billboard = false
	c.pose_playing = false
	c.update_mode = Toon25DCharacter.UpdateMode.MANUAL
	return c


# Plays every view of f and prints one line per view (a line per file would be megabytes):
# {"view_of": file name, "set": which character, "i": view index, "entry": {...}}.
func _play(c: Toon25DCharacter, f: Dictionary, set_name: String, read_nodes: bool) -> void:
	var views: Array = f["views"]
	for i in range(views.size()):
		var v: Dictionary = views[i]
		var a: Array = []
		if v.has("matrix"):
			a = ViewTable.matrix_to_angles(v["matrix"])
		else:
			a = v["angles"]
		c.yaw = a[0]
		c.pitch = a[1]
		c.roll = a[2]
		c.pose_time = v["time"]
		c.mode = Toon25DCharacter.Mode.SMOOTH if v["smooth"] else Toon25DCharacter.Mode.LIMITED
		var entry: Dictionary = {}
		if read_nodes:
			c.update_view()
			entry["view"] = _slim(c.last_view)
			entry["applied"] = _read_nodes(c)
		else:
			entry["view"] = _slim(c.compute_view())
		var line: Dictionary = {"view_of": f["name"], "set": set_name, "i": i, "entry": entry}
		print("TOON25D_JSON ", JSON.stringify(line, "", false, true))


func _slim(view: Dictionary) -> Dictionary:
	var out: Dictionary = {}
	for key in [
		"yaw", "pitch", "roll", "root_roll", "cells", "poses", "translation", "roll_deg",
		"visible", "weights", "color", "color_linear"
	]:
		out[key] = view.get(key)
	return out


func _read_nodes(c: Toon25DCharacter) -> Dictionary:
	var parts: Array = []
	var root: Node3D = c.model_root
	for i in range(c.data.part_count()):
		var node: Node3D = root.get_node(NodePath(c.data.part_paths[i]))
		var xf: Transform3D = node.transform
		var entry: Dictionary = {
			"origin": [xf.origin.x, xf.origin.y, xf.origin.z],
			"roll": atan2(xf.basis.x.y, xf.basis.x.x),
			"scale": [xf.basis.x.length(), xf.basis.y.length(), xf.basis.z.length()],
			"visible": node.visible,
		}
		var w: Array = []
		var mi := node as MeshInstance3D
		if mi != null and mi.mesh != null:
			for t in range(mi.mesh.get_blend_shape_count()):
				w.append(mi.get_blend_shape_value(t))
			var m: Material = mi.material_override
			entry["override"] = m != null
			if m is BaseMaterial3D:
				var col: Color = (m as BaseMaterial3D).albedo_color
				entry["albedo"] = [col.r, col.g, col.b, col.a]
		entry["weights"] = w
		parts.append(entry)
	var rb: Basis = root.transform.basis
	return {"parts": parts, "root_roll": atan2(rb.x.y, rb.x.x)}
