extends Node3D
# Godot 4.6 crowd benchmark for the toon25d addon (benchmarks/bench_godot.py): N
# Toon25DCharacters of one .glb in front of an orbiting Camera3D, timing the characters'
# advance() in GDScript, and the frame rate against the same crowd drawn static.
#
# The job (res://job.json): {"glb": res path, "cases": [{"renderer": 0 GPU / 1 NODES,
# "count", "drawn", "frames", "bursts", "warmup"}]}.
# Per case it prints "TOON25D_JSON {...}" (see _case), then "TOON25D_DONE".
#
# Every character: use_camera and billboard on, update_mode MANUAL, its own instance of the
# imported scene (imported once per renderer, then duplicated: the Toon25DData on the model
# root is shared, so the GPU renderer shares its mesh and textures). An updated frame calls
# advance(1/60) on every character, timed with Time.get_ticks_usec(); the camera moves every
# frame (static frames too), so every character's view changes every frame.
#
# A drawn case alternates bursts of static frames (the characters as their last update left
# them, never advanced) and updated frames, each frame ended at RenderingServer.frame_post_draw,
# so that its frame rate includes drawing. An undrawn case runs its updated frames with
# RenderingServer.render_loop_enabled off (the same scene, camera and calls, the drawing
# skipped, each frame ended at SceneTree.process_frame): for the crowds that software WebGL
# would take seconds a frame to draw. Undrawn frames also time the scene tree's transform
# notifications that follow the updates in the same process step (FrameStamp).

const Extension = preload("res://addons/toon25d/toon25d_gltf_extension.gd")
const CharacterScript = preload("res://addons/toon25d/toon25d_character.gd")
const ViewTable = preload("res://addons/toon25d/view_table.gd")
const DELTA = 1.0 / 60.0

var cam: Camera3D
var stamp: FrameStamp
var center := Vector3.ZERO
var radius: float = 10.0
var orbit: float = 0.0
var camera_xf: Transform3D  # (the profile reads the moved camera's transform into it)


func _ready() -> void:
	var job: Dictionary = JSON.parse_string(FileAccess.get_file_as_string("res://job.json"))
	GLTFDocument.register_gltf_document_extension(Extension.new())
	RenderingServer.set_default_clear_color(Color(0.2, 0.2, 0.25, 1.0))
	cam = Camera3D.new()
	cam.fov = 50.0
	cam.near = 0.05
	cam.far = 1000.0
	add_child(cam)
	cam.current = true
	stamp = FrameStamp.new()
	stamp.process_priority = -1000000  # the first _process of every frame
	add_child(stamp)
	var bytes: PackedByteArray = FileAccess.get_file_as_bytes(job["glb"])
	var templates: Dictionary = {}  # renderer: [imported scene, import ms]
	for case in job["cases"]:
		var renderer: int = int(case["renderer"])
		if not templates.has(renderer):
			var t0: int = Time.get_ticks_usec()
			var scene: Node3D = _import(bytes)
			templates[renderer] = [scene, (Time.get_ticks_usec() - t0) / 1000.0]
		await _case(templates[renderer][0], case, templates[renderer][1])
	for r in templates:
		templates[r][0].free()
	print("TOON25D_DONE")


# The .glb as a scene (the extension stores the Toon25DData on its model root).
func _import(bytes: PackedByteArray) -> Node3D:
	var doc := GLTFDocument.new()
	var state := GLTFState.new()
	if doc.append_from_buffer(bytes, "", state) != OK:
		push_error("bench_crowd4: the .glb does not import")
		return Node3D.new()
	return doc.generate_scene(state) as Node3D


# N characters on a square grid on the ground (XZ), the camera's orbit fitted around them.
func _crowd(template: Node3D, renderer: int, n: int) -> Array:
	var chars: Array = []
	var cols: int = ceili(sqrt(float(n)))
	var rows: int = ceili(float(n) / cols)
	var spacing: float = 1.0
	for i in range(n):
		var c: Toon25DCharacter = CharacterScript.new()
		c.renderer = renderer
		c.use_camera = true
		c.billboard = true
		c.update_mode = Toon25DCharacter.UpdateMode.MANUAL
		c.add_child(template.duplicate())
		add_child(c)
		if i == 0:
			var b: AABB = c.data.bounds
			spacing = 1.25 * maxf(b.size.x, b.size.y)
		chars.append(c)
	for i in range(n):
		var x: float = (i % cols - (cols - 1) * 0.5) * spacing
		var z: float = (i / cols - (rows - 1) * 0.5) * spacing
		chars[i].position = Vector3(x, 0.0, z)
	var b0: AABB = chars[0].data.bounds
	center = Vector3(0.0, b0.position.y + 0.5 * b0.size.y, 0.0)
	# The grid's half diagonal plus a character, within the vertical field of view.
	var extent: float = 0.5 * spacing * sqrt(float(cols * cols + rows * rows)) + spacing
	radius = extent / tan(deg_to_rad(0.5 * cam.fov)) * 1.1
	orbit = 0.0
	return chars


func _free_crowd(chars: Array) -> void:
	for c in chars:
		remove_child(c)
		c.free()


# The camera one step further on its orbit: round the crowd, bobbing in height, so that every
# character's yaw and pitch to it change every frame.
func _move_camera() -> void:
	orbit += 1.0
	var a: float = deg_to_rad(orbit * 1.5)
	var h: float = radius * (0.35 + 0.25 * sin(deg_to_rad(orbit * 4.0)))
	cam.position = center + Vector3(radius * sin(a), h, radius * cos(a))
	cam.look_at(center, Vector3.UP)


func _next_frame(drawn: bool) -> void:
	if drawn:
		await RenderingServer.frame_post_draw
	else:
		await get_tree().process_frame


# One burst of frames, static (no updates) or updated: [wall us, the update us of each frame,
# the notification us of each updated frame (undrawn: from the end of the updates to the
# first _process, the scene tree's transform notifications of the nodes the updates moved)].
func _burst(chars: Array, frames: int, update: bool, drawn: bool) -> Array:
	var per_frame: Array = []
	var notify: Array = []
	await _next_frame(drawn)
	var start: int = Time.get_ticks_usec()
	for f in range(frames):
		_move_camera()
		if update:
			var t0: int = Time.get_ticks_usec()
			for c in chars:
				c.advance(DELTA)
			var t1: int = Time.get_ticks_usec()
			per_frame.append(t1 - t0)
			await _next_frame(drawn)
			if not drawn:  # (drawn frames resume after drawing: the stamp is the next frame's)
				notify.append(stamp.at - t1)
		else:
			await _next_frame(drawn)
	return [Time.get_ticks_usec() - start, per_frame, notify]


# Prints {"renderer", "active" (the renderer playing), "count", "drawn", "frames" (updated, timed),
# "us_per_char_median", "us_per_char_p90", "us_per_char_min", "update_us_per_frame" (the
# whole crowd's advance() calls, per updated frame), "notify_us_per_frame" (undrawn: the
# transform notifications after them, per updated frame; see _burst), "fps_update",
# "fps_static" (per burst; static bursts in drawn cases only), "create_us_per_char",
# "import_ms", "shared_data" (every character holds the same Toon25DData)}.
func _case(template: Node3D, case: Dictionary, import_ms: float) -> void:
	var renderer: int = int(case["renderer"])
	var n: int = int(case["count"])
	var drawn: bool = bool(case["drawn"])
	var frames: int = int(case["frames"])
	var t0: int = Time.get_ticks_usec()
	var chars: Array = _crowd(template, renderer, n)
	var create_us: float = float(Time.get_ticks_usec() - t0)
	var shared: bool = true
	for c in chars:
		shared = shared and c.data == chars[0].data
		c.update_view()  # one view, so that static frames draw a posed character
	RenderingServer.render_loop_enabled = drawn
	for f in range(int(case["warmup"])):
		_move_camera()
		for c in chars:
			c.advance(DELTA)
		await _next_frame(drawn)
	var update_us: Array = []
	var notify_us: Array = []
	var fps_static: Array = []
	var fps_update: Array = []
	for b in range(int(case["bursts"])):
		if drawn:
			var s: Array = await _burst(chars, frames, false, drawn)
			fps_static.append(frames * 1e6 / s[0])
		var u: Array = await _burst(chars, frames, true, drawn)
		fps_update.append(frames * 1e6 / u[0])
		update_us.append_array(u[1])
		notify_us.append_array(u[2])
	RenderingServer.render_loop_enabled = true
	var per_char: Array = []
	for t in update_us:
		per_char.append(float(t) / n)
	per_char.sort()
	var out: Dictionary = {
		"renderer": _renderer_name(renderer),
		"active": _renderer_name(chars[0].active_renderer),
		"count": n,
		"drawn": drawn,
		"frames": update_us.size(),
		"us_per_char_median": _quantile(per_char, 0.5),
		"us_per_char_p90": _quantile(per_char, 0.9),
		"us_per_char_min": per_char[0],
		"update_us_per_frame": update_us,
		"notify_us_per_frame": notify_us,
		"fps_update": fps_update,
		"fps_static": fps_static,
		"create_us_per_char": create_us / n,
		"import_ms": import_ms,
		"shared_data": shared,
	}
	print("TOON25D_JSON ", JSON.stringify(out))
	_free_crowd(chars)


func _renderer_name(renderer: int) -> String:
	return "GPU" if renderer == Toon25DCharacter.Renderer.GPU else "NODES"


func _quantile(sorted: Array, q: float) -> float:
	if sorted.is_empty():
		return NAN
	var at: float = q * (sorted.size() - 1)
	var lo: int = floori(at)
	var hi: int = mini(lo + 1, sorted.size() - 1)
	return lerpf(sorted[lo], sorted[hi], at - lo)


# The time of the frame's first _process call: the scene tree calls it after the process_frame
# signal (where undrawn frames run their updates) and the transform notifications that follow.
class FrameStamp:
	extends Node
	var at: int = 0

	func _process(_delta: float) -> void:
		at = Time.get_ticks_usec()
