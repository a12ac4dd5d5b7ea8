extends Node3D
# Godot 4.6 crowd benchmark for the toon25d addon (benchmarks/bench_godot.py): N
# Toon25DCharacters of one .glb in front of an orbiting Camera3D, timing the characters'
# advance() in GDScript, and the frame rate against the same crowd drawn static.
#
# The job (res://job.json): {"glb": res path, "cases": [{"renderer": 0 GPU / 1 NODES,
# "count", "drawn", "frames", "bursts", "warmup", "proposed" (optional: ProposedCharacter)}],
# "profiles": [{"count", "frames"}]}.
# Per case it prints "TOON25D_JSON {...}" (see _case), per profile one more (see _profile),
# then "TOON25D_DONE".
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
const PIECES = [
	"pose_time",
	"get_camera",
	"angles",
	"time_wrap",
	"set_shader_parameter",
	"has_connections",
	"billboard",
]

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
	for p in job.get("profiles", []):
		if not templates.has(Toon25DCharacter.Renderer.GPU):
			templates[Toon25DCharacter.Renderer.GPU] = [_import(bytes), 0.0]
		await _profile(
			templates[Toon25DCharacter.Renderer.GPU][0], int(p["count"]), int(p["frames"])
		)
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
func _crowd(template: Node3D, renderer: int, n: int, proposed: bool = false) -> Array:
	var chars: Array = []
	var cols: int = ceili(sqrt(float(n)))
	var rows: int = ceili(float(n) / cols)
	var spacing: float = 1.0
	for i in range(n):
		var c: Toon25DCharacter = ProposedCharacter.new() if proposed else CharacterScript.new()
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


# Prints {"renderer", "active" (the renderer playing), "proposed" (the characters are
# ProposedCharacter and its update ran), "count", "drawn", "frames" (updated, timed),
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
	var proposed: bool = bool(case.get("proposed", false))
	var t0: int = Time.get_ticks_usec()
	var chars: Array = _crowd(template, renderer, n, proposed)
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
		"proposed": proposed and chars[0].get("_smooth_written") != -1,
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


# Where the GPU renderer's advance() goes (undrawn frames, as the undrawn cases): per frame
# the node's own advance() on every character, a copy of its _update_gpu with a clock around
# each piece on every character, then advance() again (the camera's moved transform computed
# before them). Prints {"profile": true, "count", "frames", "advance" (us per character),
# "advance_again" (the same frame's second call), "copy" (the timed copy, whole), every
# piece of PIECES (us per character, one clock reading included), "clock_us" (one
# Time.get_ticks_usec() call)}.
func _profile(template: Node3D, n: int, frames: int) -> void:
	var chars: Array = _crowd(template, Toon25DCharacter.Renderer.GPU, n)
	var sums: Dictionary = {"advance": 0.0, "advance_again": 0.0, "copy": 0.0}
	for k in PIECES:
		sums[k] = 0.0
	var warmup: int = 5
	RenderingServer.render_loop_enabled = false
	for f in range(frames + warmup):
		_move_camera()
		# The moved camera's global transform computed here, so that no one of the loops
		# pays it (it is the frame's, not a character's).
		camera_xf = cam.global_transform
		var t0: int = Time.get_ticks_usec()
		for c in chars:
			c.advance(DELTA)
		var t1: int = Time.get_ticks_usec()
		var pieces: Dictionary = {}
		for k in PIECES:
			pieces[k] = 0
		for c in chars:
			_timed_update(c, pieces)
		var t2: int = Time.get_ticks_usec()
		for c in chars:
			c.advance(DELTA)
		var t3: int = Time.get_ticks_usec()
		if f >= warmup:
			sums["advance_again"] += float(t3 - t2) / n
			sums["advance"] += float(t1 - t0) / n
			sums["copy"] += float(t2 - t1) / n
			for k in PIECES:
				sums[k] += float(pieces[k]) / n
		await get_tree().process_frame
	RenderingServer.render_loop_enabled = true
	var out: Dictionary = {"profile": true, "count": n, "frames": frames}
	for k in sums:
		out[k] = sums[k] / frames
	var reads: int = 20000
	var c0: int = Time.get_ticks_usec()
	var dummy: int = 0
	for i in range(reads):
		dummy += Time.get_ticks_usec()
	out["clock_us"] = float(Time.get_ticks_usec() - c0) / reads
	print("TOON25D_JSON ", JSON.stringify(out))
	_free_crowd(chars)


# toon25d_character.gd advance() -> update_view() -> _update_gpu() -> _billboard(), the same
# calls in the same order (use_camera on, a camera, no signal connected), each piece timed
# into pieces (us, summed over the characters).
func _timed_update(c: Toon25DCharacter, pieces: Dictionary) -> void:
	var t: int = Time.get_ticks_usec()
	if c.pose_playing:
		c.pose_time += DELTA * c.pose_speed
	var t1: int = Time.get_ticks_usec()
	pieces["pose_time"] += t1 - t
	var camera: Camera3D = c.get_camera()
	var t2: int = Time.get_ticks_usec()
	pieces["get_camera"] += t2 - t1
	var r: Basis = (
		camera.global_transform.basis.orthonormalized().transposed()
		* c.global_transform.basis.orthonormalized()
	)
	var s: float = clampf(r.y.z, -1.0, 1.0)
	c.pitch = asin(s) * ViewTable.RAD2DEG
	if absf(absf(s) - 1.0) < ViewTable.GIMBAL:
		c.yaw = atan2(r.z.x, r.x.x) * ViewTable.RAD2DEG
		c.roll = 0.0
	else:
		c.yaw = atan2(-r.x.z, r.z.z) * ViewTable.RAD2DEG
		c.roll = atan2(-r.y.x, r.y.y) * ViewTable.RAD2DEG
	var t3: int = Time.get_ticks_usec()
	pieces["angles"] += t3 - t2
	var data: Toon25DData = c.data
	var pt: float = c.pose_time
	if data.loop and data.duration > 0.0 and data.pose_times.size() > 1:
		pt = data.pose_times[0] + fposmod(pt - data.pose_times[0], data.duration)
	var v := Vector4(c.yaw, c.pitch, c.roll, pt)
	var smooth: bool = c.mode == Toon25DCharacter.Mode.SMOOTH
	var t4: int = Time.get_ticks_usec()
	pieces["time_wrap"] += t4 - t3
	for m in c._gpu_materials:
		m.set_shader_parameter("view", v)
		m.set_shader_parameter("smooth_mode", smooth)
	var t5: int = Time.get_ticks_usec()
	pieces["set_shader_parameter"] += t5 - t4
	var watched: bool = c.has_connections("view_computed") or c.has_connections("view_applied")
	var t6: int = Time.get_ticks_usec()
	pieces["has_connections"] += t6 - t5
	var cam2: Camera3D = c.get_camera()
	if c.billboard and cam2 != null and c.character != null:
		var sc: Vector3 = c.global_transform.basis.get_scale()
		var cb: Basis = cam2.global_transform.basis.orthonormalized()
		c.character.global_transform = Transform3D(
			Basis(cb.x * sc.x, cb.y * sc.y, cb.z * sc.z), c.global_transform.origin
		)
	pieces["billboard"] += Time.get_ticks_usec() - t6
	if watched:
		push_warning("bench_crowd4: a character's view signals are connected")


# The proposed GPU update as the node's own code (the same members, no outside access): the
# camera looked up and the transforms read once, StringName literals for the signal names,
# smooth_mode written only when the mode changed, the billboard turning the GPU mesh rather
# than the character's root (the same drawing; the hidden part nodes stay put).
class ProposedCharacter:
	extends "res://addons/toon25d/toon25d_character.gd"
	var _smooth_written: int = -1

	func _update_gpu() -> void:
		var cam: Camera3D = get_camera() if use_camera or billboard else null
		var own: Transform3D = global_transform
		var cb := Basis.IDENTITY
		if cam != null:
			cb = cam.global_transform.basis.orthonormalized()
		if use_camera and cam != null:
			var r: Basis = cb.transposed() * own.basis.orthonormalized()
			var s: float = clampf(r.y.z, -1.0, 1.0)
			pitch = asin(s) * ViewTable.RAD2DEG
			if absf(absf(s) - 1.0) < ViewTable.GIMBAL:
				yaw = atan2(r.z.x, r.x.x) * ViewTable.RAD2DEG
				roll = 0.0
			else:
				yaw = atan2(-r.x.z, r.z.z) * ViewTable.RAD2DEG
				roll = atan2(-r.y.x, r.y.y) * ViewTable.RAD2DEG
		else:
			var a: Array = ViewTable.canonical_angles(yaw, pitch, roll)
			yaw = a[0]
			pitch = a[1]
			roll = a[2]
		var t: float = pose_time
		if data.loop and data.duration > 0.0 and data.pose_times.size() > 1:
			t = data.pose_times[0] + fposmod(t - data.pose_times[0], data.duration)
		var v := Vector4(yaw, pitch, roll, t)
		var smooth: int = 1 if mode == Mode.SMOOTH else 0
		for m in _gpu_materials:
			m.set_shader_parameter(&"view", v)
			if smooth != _smooth_written:
				m.set_shader_parameter(&"smooth_mode", smooth == 1)
		_smooth_written = smooth
		var watched: bool = has_connections(&"view_computed") or has_connections(&"view_applied")
		if watched:
			last_view = {
				"yaw": yaw,
				"pitch": pitch,
				"roll": roll,
				"pose_time": pose_time,
				"smooth": smooth == 1
			}
			view_computed.emit(last_view)
		if billboard and cam != null and _gpu != null:
			# The GPU mesh turns alone: turning the character's root would also mark its
			# hidden part nodes' transforms changed, every frame.
			var sc: Vector3 = own.basis.get_scale()
			_gpu.global_transform = Transform3D(
				Basis(cb.x * sc.x, cb.y * sc.y, cb.z * sc.z), own.origin
			)
		if watched:
			view_applied.emit(last_view)


# The time of the frame's first _process call: the scene tree calls it after the process_frame
# signal (where undrawn frames run their updates) and the transform notifications that follow.
class FrameStamp:
	extends Node
	var at: int = 0

	func _process(_delta: float) -> void:
		at = Time.get_ticks_usec()
