@icon("res://addons/toon25d/icon.svg")
class_name Toon25DCharacter
extends Node3D
## A toon25d character: a view-dependent 2.5D cartoon played from the camera.
##
## Holds an imported toon25d .glb (set [member character_scene], or add the
## imported scene as a child). Every update it computes the rotation of the
## character relative to the camera, turns the character to face the camera (a
## billboard), looks the view up in the file's tables and sets every part:
## translation, roll, visibility, morph weights and material color.
##
## The tables are read at import time by the toon25d import plugin (enable the
## plugin before importing, or reimport) and stored on the imported scene; without
## them the node reads [member glb_path] at run time.
##
## Two renderers play the same tables: GPU (the default) blends them in a vertex
## shader, one mesh per character, so a frame costs the node its angles, its
## billboard and two shader parameters; NODES sets every part's node, morph
## weights and material from GDScript (view_table.gd and view_apply.gd, shared
## with the Godot 3 tests), and honours views edited in [signal view_computed].
##
## Characters that were not imported in the editor (mods, downloads) load at
## run time with [method load_glb].

## Emitted with the computed view before it is applied: handlers may edit the
## Dictionary (see view_table.gd evaluate()) to override any part's values.
signal view_computed(view: Dictionary)
## Emitted after the view is applied to the nodes.
signal view_applied(view: Dictionary)

enum Mode { SMOOTH, LIMITED }
enum UpdateMode { PROCESS, PHYSICS, MANUAL }
enum Renderer { GPU, NODES }

const ViewTable = preload("view_table.gd")
const ViewApply = preload("view_apply.gd")
const TablesLoader = preload("tables_loader.gd")
const GpuCharacter = preload("gpu_character.gd")
const DataScript = preload("toon25d_data.gd")

## The imported toon25d .glb (a PackedScene). Instanced as a child when the node
## is ready; leave empty if the imported scene is already a child.
@export var character_scene: PackedScene
## Read the tables from this .glb at run time when the imported scene has none
## (the import plugin was off). In an exported game the .glb itself must be
## exported too (add "*.glb" to the export's non-resource files filter).
@export_file("*.glb") var glb_path: String = ""

## SMOOTH: multilinear blend of the neighbouring cells. LIMITED: the nearest
## cell (with the default 10-degree grid, the paper's limited-style camera).
@export var mode: Mode = Mode.SMOOTH
## GPU: the tables blended in a vertex shader, one mesh (two draw calls) per
## character, a few microseconds of CPU a frame. NODES: every part's node set from
## GDScript (about 48 us per part), for games that edit the view in
## [signal view_computed] or animate the part nodes themselves. Set it before the
## node is ready (or call [method load_glb] after changing it).
@export var renderer: Renderer = Renderer.GPU
## When the view is updated: every frame, every physics tick, or only when
## game code calls [method advance].
@export var update_mode: UpdateMode = UpdateMode.PROCESS:
	set(value):
		update_mode = value
		_sync_processing()

@export_group("View")
## The camera to play against; empty: the viewport's current camera.
@export var camera_path: NodePath
## Compute yaw, pitch and roll from the camera. Off: set them yourself.
@export var use_camera: bool = true
## Turn the character's drawing to face the camera every update.
@export var billboard: bool = true
## Degrees: the view's yaw (the character's turn about its up axis), pitch and
## roll. Outputs while [member use_camera] is on, inputs when it is off.
@export_range(-180.0, 180.0, 0.1, "or_less", "or_greater") var yaw: float = 0.0
@export_range(-90.0, 90.0, 0.1) var pitch: float = 0.0
@export_range(-180.0, 180.0, 0.1, "or_less", "or_greater") var roll: float = 0.0

@export_group("Pose")
## Seconds on the file's pose timeline (walk cycles and other posed models).
@export var pose_time: float = 0.0
## Advance [member pose_time] by delta * pose_speed on every update.
@export var pose_playing: bool = true
@export var pose_speed: float = 1.0

@export_group("Parts")
## Set the parts' material colors (each part gets its own material copy).
@export var apply_colors: bool = true

## The instanced or child character scene.
var character: Node3D
## The character's model root (the node made from the file's root node).
var model_root: Node3D
## The character's data (typed tables and meshes), null until the node is ready.
var data: Toon25DData
## The tables (see gltf_tables.gd), empty until the node is ready.
var tables: Dictionary = {}
## The last view applied: with NODES the full view (see view_table.gd
## evaluate()); with GPU the angles, the mode and the pose time only.
var last_view: Dictionary = {}
## The renderer actually playing (GPU falls back to NODES for data it cannot
## play, with a warning).
var active_renderer: Renderer = Renderer.GPU

## The GPU renderer's mesh (a child of this node, turned to face the camera), or
## null with NODES. The imported scene stays in the tree, hidden and unmoved.
var gpu_mesh: MeshInstance3D

var _binding: Dictionary = {}
var _gpu_materials: Array = []
var _gpu_smooth: int = -1
# The GPU mesh's place under the billboard: the imported scene's transforms from its
# root down to where the model root hangs (identity for a run-time load).
var _gpu_chain: Transform3D = Transform3D.IDENTITY
var _load_error: String = ""


func _ready() -> void:
	if not is_ready_to_play():  # load_glb() before the node entered the tree has loaded it
		_load()
	_sync_processing()
	if update_mode != UpdateMode.MANUAL:
		update_view()


func _process(delta: float) -> void:
	if update_mode == UpdateMode.PROCESS:
		advance(delta)


func _physics_process(delta: float) -> void:
	if update_mode == UpdateMode.PHYSICS:
		advance(delta)


## Whether the tables are loaded and bound to the character's nodes.
func is_ready_to_play() -> bool:
	return gpu_mesh != null or not _binding.is_empty()


## Advance the pose time by [param delta] seconds (times [member pose_speed],
## when [member pose_playing]) and update the view. Call it yourself with
## [member update_mode] MANUAL.
func advance(delta: float) -> void:
	if not is_ready_to_play():
		return
	if pose_playing:
		pose_time += delta * pose_speed
	update_view()


## Compute the view from the camera (or the angle properties) and apply it.
func update_view() -> void:
	if not is_ready_to_play():
		return
	if gpu_mesh != null:
		_update_gpu()
		return
	var view: Dictionary = compute_view()
	view_computed.emit(view)
	apply_view(view)
	view_applied.emit(view)


## The view for the current camera (or angles), pose time and mode, without
## applying it: the full view of view_table.gd evaluate() (every part's values),
## whichever renderer plays. Updates [member yaw], [member pitch] and
## [member roll] when [member use_camera] is on.
func compute_view() -> Dictionary:
	var smooth: bool = mode == Mode.SMOOTH
	if _update_angles(get_camera(), global_transform):
		return ViewTable.evaluate_canonical(tables, yaw, pitch, roll, pose_time, smooth)
	return ViewTable.evaluate(tables, yaw, pitch, roll, pose_time, smooth)


# With use_camera and a camera: yaw, pitch, roll from it (canonical); true.
# Otherwise false (the angle properties are the inputs, not yet canonical).
func _update_angles(cam: Camera3D, own: Transform3D) -> bool:
	if not use_camera or cam == null:
		return false
	# R = C^T M: character to camera. Basis columns are the axes, so row i column j
	# of R is r[j][i]; the angles follow view_table.gd matrix_to_angles.
	var r: Basis = (
		cam.global_transform.basis.orthonormalized().transposed() * own.basis.orthonormalized()
	)
	var s: float = clampf(r.y.z, -1.0, 1.0)
	pitch = asin(s) * ViewTable.RAD2DEG
	if absf(absf(s) - 1.0) < ViewTable.GIMBAL:
		yaw = atan2(r.z.x, r.x.x) * ViewTable.RAD2DEG
		roll = 0.0
	else:
		yaw = atan2(-r.x.z, r.z.z) * ViewTable.RAD2DEG
		roll = atan2(-r.y.x, r.y.y) * ViewTable.RAD2DEG
	return true


# The GPU renderer's frame: the angles and the pose time into the two materials, and
# the mesh turned to the camera. Measured costs per character (benchmarks/bench_godot.py)
# shaped it: one camera lookup and one read of our transform, StringName literals, the
# mode written only when it changes, and the GPU mesh turned rather than the imported
# scene (turning that marks its hidden part nodes moved too).
func _update_gpu() -> void:
	var cam: Camera3D = get_camera()
	var own: Transform3D = global_transform
	if not _update_angles(cam, own):
		var a: Array = ViewTable.canonical_angles(yaw, pitch, roll)
		yaw = a[0]
		pitch = a[1]
		roll = a[2]
	var t: float = pose_time
	if data.loop and data.duration > 0.0 and data.pose_times.size() > 1:
		t = data.pose_times[0] + fposmod(t - data.pose_times[0], data.duration)
	var v := Vector4(yaw, pitch, roll, t)
	for m in _gpu_materials:
		m.set_shader_parameter(&"view", v)
	var smooth: int = 1 if mode == Mode.SMOOTH else 0
	if smooth != _gpu_smooth:
		for m in _gpu_materials:
			m.set_shader_parameter(&"smooth_mode", smooth == 1)
		_gpu_smooth = smooth
	var watched: bool = has_connections(&"view_computed") or has_connections(&"view_applied")
	if watched:
		last_view = {
			"yaw": yaw, "pitch": pitch, "roll": roll, "pose_time": pose_time, "smooth": smooth == 1
		}
		view_computed.emit(last_view)
	if billboard and cam != null:
		gpu_mesh.global_transform = _billboard_transform(cam, own) * _gpu_chain
	else:
		gpu_mesh.transform = character.transform * _gpu_chain
	if watched:
		view_applied.emit(last_view)


## Apply a view (from [method compute_view], edited or not) to the parts, and
## turn the character to face the camera when [member billboard] is on.
func apply_view(view: Dictionary) -> void:
	if gpu_mesh != null:
		push_warning(
			"Toon25DCharacter %s: apply_view() needs renderer NODES (the GPU renderer plays the tables)"
			% name
		)
		return
	ViewApply.apply(_binding, view, apply_colors)
	last_view = view
	_billboard()


func _billboard() -> void:
	var cam: Camera3D = get_camera()
	if billboard and cam != null and character != null:
		character.global_transform = _billboard_transform(cam, global_transform)


# The drawing lies in the character's XY plane, +Z toward the viewer: the camera's axes
# (a screen-aligned billboard), keeping our origin and scale.
func _billboard_transform(cam: Camera3D, own: Transform3D) -> Transform3D:
	var s: Vector3 = own.basis.get_scale()
	var c: Basis = cam.global_transform.basis.orthonormalized()
	return Transform3D(Basis(c.x * s.x, c.y * s.y, c.z * s.z), own.origin)


## The camera played against.
func get_camera() -> Camera3D:
	if not camera_path.is_empty():
		return get_node_or_null(camera_path) as Camera3D
	var vp: Viewport = get_viewport()
	return vp.get_camera_3d() if vp != null else null


## Set the view angles (degrees) and stop following the camera.
func set_view_angles(new_yaw: float, new_pitch: float, new_roll: float) -> void:
	use_camera = false
	yaw = new_yaw
	pitch = new_pitch
	roll = new_roll


func _sync_processing() -> void:
	if not is_inside_tree():
		return
	set_process(update_mode == UpdateMode.PROCESS)
	set_physics_process(update_mode == UpdateMode.PHYSICS)


func _load() -> void:
	if character == null and character_scene != null:
		character = character_scene.instantiate() as Node3D
		if character == null:
			push_error("Toon25DCharacter %s: character_scene is not a 3D scene" % name)
			return
		add_child(character)
	if character == null:
		for c in get_children():
			if c is Node3D and c != gpu_mesh:
				character = c as Node3D
				break
	if character == null:
		if glb_path != "":
			var err: Error = load_glb(glb_path)
			if err != OK:
				push_error("Toon25DCharacter %s: %s" % [name, _load_error])
			return
		push_error("Toon25DCharacter %s: no character (set character_scene or glb_path)" % name)
		return
	model_root = _find_meta(character)
	var stored: Variant = null
	if model_root != null:
		stored = model_root.get_meta(TablesLoader.META)
	if stored is Toon25DData:
		data = stored
	elif stored is Dictionary:
		# Imported by an older addon (tables only): the NODES renderer plays them.
		tables = stored
	elif glb_path != "":
		var got: Variant = DataScript.from_file(glb_path)
		if got is String:
			push_error("Toon25DCharacter %s: %s" % [name, got])
			return
		data = got
		model_root = _find_parts_parent(character, Array(data.part_names))
		data.use_part_names_as_paths()
	else:
		push_error(
			(
				(
					"Toon25DCharacter %s: the character has no toon25d tables: enable the toon25d"
					+ " plugin and reimport the .glb, or set glb_path"
				)
				% name
			)
		)
		return
	_play()


## Load a toon25d .glb at run time and play it, replacing the current character:
## [param source] is a path (res://, user:// or a file system path) or the file's
## bytes (a PackedByteArray). For characters that were not imported in the editor
## (mods, downloads). Returns OK, or an error code with the reason pushed as an
## error (and in [method get_load_error]); the current character stays on error.
func load_glb(source: Variant) -> Error:
	var got: Variant = null
	if source is PackedByteArray:
		got = DataScript.from_bytes(source)
	elif source is String:
		got = DataScript.from_file(source)
	else:
		got = "load_glb takes a path or a PackedByteArray, not %s" % type_string(typeof(source))
	if got is String:
		_load_error = got
		push_error("Toon25DCharacter %s: %s" % [name, got])
		return ERR_INVALID_DATA
	var new_character: Node3D = null
	var new_root: Node3D = null
	if renderer == Renderer.NODES or got.gpu_problem() != "":
		var bytes: PackedByteArray = (
			source if source is PackedByteArray else FileAccess.get_file_as_bytes(source)
		)
		var doc := GLTFDocument.new()
		var state := GLTFState.new()
		if doc.append_from_buffer(bytes, "", state) != OK:
			_load_error = "the .glb does not import (GLTFDocument.append_from_buffer failed)"
			push_error("Toon25DCharacter %s: %s" % [name, _load_error])
			return ERR_INVALID_DATA
		new_character = doc.generate_scene(state) as Node3D
		new_root = _find_parts_parent(new_character, Array(got.part_names))
		got.use_part_names_as_paths()
	else:
		new_character = Node3D.new()
		new_character.name = String(got.model).validate_node_name() if got.model != "" else "Character"
	_unload()
	character = new_character
	model_root = new_root
	data = got
	add_child(character)
	_play()
	if is_ready_to_play() and update_mode != UpdateMode.MANUAL and is_inside_tree():
		update_view()
	return OK


## The reason the last [method load_glb] failed ("" after a success).
func get_load_error() -> String:
	return _load_error


func _unload() -> void:
	if gpu_mesh != null:
		gpu_mesh.queue_free()
		gpu_mesh = null
	_gpu_materials = []
	_binding = {}
	if character != null:
		character.queue_free()
	character = null
	model_root = null
	data = null
	tables = {}
	last_view = {}


# Bind the data (or legacy tables) to a renderer.
func _play() -> void:
	_load_error = ""
	if data != null:
		tables = data.tables()
	var why: String = "no typed data (reimport the .glb with this addon)"
	if data != null:
		why = data.gpu_problem()
	if renderer == Renderer.GPU and why == "":
		active_renderer = Renderer.GPU
		gpu_mesh = GpuCharacter.instance(data)
		for s in range(gpu_mesh.mesh.get_surface_count()):
			_gpu_materials.append(gpu_mesh.get_surface_override_material(s))
		# The GPU mesh replaces the part nodes: it takes the model root's place (the
		# shader applies the root's own transform), and the part nodes are hidden.
		_gpu_chain = Transform3D.IDENTITY
		if model_root != null:
			var n: Node = model_root.get_parent()
			while n != null and n != character:
				if n is Node3D:
					_gpu_chain = (n as Node3D).transform * _gpu_chain
				n = n.get_parent()
			model_root.visible = false
		_gpu_smooth = -1
		add_child(gpu_mesh)
		gpu_mesh.transform = character.transform * _gpu_chain
		return
	if renderer == Renderer.GPU:
		push_warning("Toon25DCharacter %s: GPU renderer unavailable (%s): NODES plays" % [name, why])
	active_renderer = Renderer.NODES
	if model_root == null:
		push_error("Toon25DCharacter %s: the part nodes were not found" % name)
		return
	_binding = ViewApply.bind(model_root, tables, true)
	if _binding.has("error"):
		push_error("Toon25DCharacter %s: %s" % [name, _binding["error"]])
		_binding = {}


func _find_meta(node: Node) -> Node3D:
	if node is Node3D and node.has_meta(TablesLoader.META):
		return node as Node3D
	for c in node.get_children():
		var found: Node3D = _find_meta(c)
		if found != null:
			return found
	return null


func _find_parts_parent(node: Node, names: Array) -> Node3D:
	var all: bool = node is Node3D and names.size() > 0
	for n in names:
		if not all:
			break
		all = node.has_node(NodePath(String(n).validate_node_name()))
	if all:
		return node as Node3D
	for c in node.get_children():
		var found: Node3D = _find_parts_parent(c, names)
		if found != null:
			return found
	return null
