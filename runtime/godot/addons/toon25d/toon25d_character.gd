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
## The per-frame logic is view_table.gd (shared with the Godot 3 tests); this
## node only connects it to the scene tree.

## Emitted with the computed view before it is applied: handlers may edit the
## Dictionary (see view_table.gd evaluate()) to override any part's values.
signal view_computed(view: Dictionary)
## Emitted after the view is applied to the nodes.
signal view_applied(view: Dictionary)

enum Mode { SMOOTH, LIMITED }
enum UpdateMode { PROCESS, PHYSICS, MANUAL }

const ViewTable = preload("view_table.gd")
const ViewApply = preload("view_apply.gd")
const TablesLoader = preload("tables_loader.gd")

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
## The tables (see gltf_tables.gd), empty until the node is ready.
var tables: Dictionary = {}
## The last view applied (see view_table.gd evaluate()).
var last_view: Dictionary = {}

var _binding: Dictionary = {}


func _ready() -> void:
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
	return not _binding.is_empty()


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
	var view: Dictionary = compute_view()
	view_computed.emit(view)
	apply_view(view)
	view_applied.emit(view)


## The view for the current camera (or angles), pose time and mode, without
## applying it. Updates [member yaw], [member pitch] and [member roll] when
## [member use_camera] is on.
func compute_view() -> Dictionary:
	var smooth: bool = mode == Mode.SMOOTH
	var cam: Camera3D = get_camera()
	if use_camera and cam != null:
		var rows: Array = ViewTable.relative_rotation(
			_axes(cam.global_transform.basis.orthonormalized()),
			_axes(global_transform.basis.orthonormalized())
		)
		var a: Array = ViewTable.matrix_to_angles(rows)
		yaw = a[0]
		pitch = a[1]
		roll = a[2]
		return ViewTable.evaluate_canonical(tables, yaw, pitch, roll, pose_time, smooth)
	return ViewTable.evaluate(tables, yaw, pitch, roll, pose_time, smooth)


## Apply a view (from [method compute_view], edited or not) to the parts, and
## turn the character to face the camera when [member billboard] is on.
func apply_view(view: Dictionary) -> void:
	ViewApply.apply(_binding, view, apply_colors)
	last_view = view
	var cam: Camera3D = get_camera()
	if billboard and cam != null and character != null:
		# The drawing lies in the character's XY plane, +Z toward the viewer: give it
		# the camera's axes (a screen-aligned billboard), keeping our origin and scale.
		var s: Vector3 = global_transform.basis.get_scale()
		var c: Basis = cam.global_transform.basis.orthonormalized()
		character.global_transform = Transform3D(
			Basis(c.x * s.x, c.y * s.y, c.z * s.z), global_transform.origin
		)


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


func _axes(b: Basis) -> Array:
	return [[b.x.x, b.x.y, b.x.z], [b.y.x, b.y.y, b.y.z], [b.z.x, b.z.y, b.z.z]]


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
			if c is Node3D:
				character = c as Node3D
				break
	if character == null:
		push_error("Toon25DCharacter %s: no character (set character_scene)" % name)
		return
	model_root = _find_meta(character)
	if model_root != null:
		tables = model_root.get_meta(TablesLoader.META)
	elif glb_path != "":
		tables = TablesLoader.read_glb_file(glb_path)
		if tables.has("error"):
			push_error("Toon25DCharacter %s: %s" % [name, tables["error"]])
			tables = {}
			return
		tables = TablesLoader.packed(tables)
		model_root = _find_parts_parent(character, tables["part_names"])
		var paths: Array = []
		for n in tables["part_names"]:
			paths.append(String(n).validate_node_name())
		tables["part_paths"] = paths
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
