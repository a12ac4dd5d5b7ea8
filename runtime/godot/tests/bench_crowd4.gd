extends Node3D
# Godot 4.6 crowd benchmark for the toon25d addon (benchmarks/bench_godot.py): N
# Toon25DCharacters of one .glb in front of an orbiting Camera3D, per renderer, timing the
# characters' advance() in GDScript and the frame rate against the same crowd drawn static.
#
# The job (res://job.json): {"glb": res path, "cases": [{"renderer": 0 GPU / 1 NODES,
# "counts": [N...]}], "frames": frames a burst, "bursts": alternating static / updated
# bursts per case, "warmup": frames before them, "profile": {"renderer", "count", "frames"}
# or absent}. Per case it prints "TOON25D_JSON {...}" (see _case), then the profile's
# (see _profile), then "TOON25D_DONE".
#
# Every character: use_camera and billboard on, update_mode MANUAL, its own instance of the
# imported scene (generated once per renderer, then duplicated: the Toon25DData on the model
# root is shared, so the GPU renderer shares its mesh and textures). Updated frames call
# advance(1/60) on every character, timed with Time.get_ticks_usec(); the camera moves every
# frame (static frames too), so every character's view changes every frame. Static frames
# draw the same characters as their last update left them. Each frame ends at
# RenderingServer.frame_post_draw, so the frame rate includes drawing.

const Extension = preload("res://addons/toon25d/toon25d_gltf_extension.gd")
const CharacterScript = preload("res://addons/toon25d/toon25d_character.gd")
const ViewTable = preload("res://addons/toon25d/view_table.gd")
const DELTA = 1.0 / 60.0

var cam: Camera3D
var center := Vector3.ZERO
var radius: float = 10.0
var orbit: float = 0.0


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
	var bytes: PackedByteArray = FileAccess.get_file_as_bytes(job["glb"])
	for case in job["cases"]:
		var t0: int = Time.get_ticks_usec()
		var template: Node3D = _import(bytes)
		var import_ms: float = (Time.get_ticks_usec() - t0) / 1000.0
		for n in case["counts"]:
			await _case(template, int(case["renderer"]), int(n), job, import_ms)
		template.free()
	if job.has("profile"):
		var p: Dictionary = job["profile"]
		var template: Node3D = _import(bytes)
		await _profile(template, int(p["renderer"]), int(p["count"]), int(p["frames"]))
		template.free()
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
	var rows: int = ceili(float(n) / cols)
	for i in range(n):
		var x: float = (i % cols - (cols - 1) * 0.5) * spacing
		var z: float = (i / cols - (rows - 1) * 0.5) * spacing
		chars[i].position = Vector3(x, 0.0, z)
	var b0: AABB = chars[0].data.bounds
	center = Vector3(0.0, b0.position.y + 0.5 * b0.size.y, 0.0)
	# The grid's half diagonal plus a character, seen within the vertical field of view.
	var extent: float = 0.5 * spacing * sqrt(float(cols * cols + rows * rows)) + spacing
	radius = extent / tan(deg_to_rad(0.5 * cam.fov)) * 1.1
	return chars


# The camera one step further on its orbit: round the crowd, bobbing in height, so that every
# character's yaw and pitch to it change every frame.
func _move_camera() -> void:
	orbit += 1.0
	var a: float = deg_to_rad(orbit * 1.5)
	var h: float = radius * (0.35 + 0.25 * sin(deg_to_rad(orbit * 4.0)))
	cam.position = center + Vector3(radius * sin(a), h, radius * cos(a))
	cam.look_at(center, Vector3.UP)


# One burst of frames: static (no updates) or updated; returns [wall us, per-frame update us].
func _burst(chars: Array, frames: int, update: bool) -> Array:
	var per_frame: Array = []
	await RenderingServer.frame_post_draw
	var start: int = Time.get_ticks_usec()
	for f in range(frames):
		_move_camera()
		if update:
			var t0: int = Time.get_ticks_usec()
			for c in chars:
				c.advance(DELTA)
			per_frame.append(Time.get_ticks_usec() - t0)
		await RenderingServer.frame_post_draw
	return [Time.get_ticks_usec() - start, per_frame]


func _case(template: Node3D, renderer: int, n: int, job: Dictionary, import_ms: float) -> void:
	var t0: int = Time.get_ticks_usec()
	var chars: Array = _crowd(template, renderer, n)
	var create_us: float = float(Time.get_ticks_usec() - t0)
	var active: int = chars[0].active_renderer
	var shared: bool = chars.size() < 2 or chars[0].data == chars[1].data
	for c in chars:
		c.update_view()  # one view, so that static frames draw a posed character
	var frames: int = int(job["frames"])
	for f in range(int(job["warmup"])):
		_move_camera()
		for c in chars:
			c.advance(DELTA)
		await RenderingServer.frame_post_draw
	var update_us: Array = []
	var fps_static: Array = []
	var fps_update: Array = []
	for b in range(int(job["bursts"])):
		var s: Array = await _burst(chars, frames, false)
		fps_static.append(frames * 1e6 / s[0])
		var u: Array = await _burst(chars, frames, true)
		fps_update.append(frames * 1e6 / u[0])
		update_us.append_array(u[1])
	var per_char: Array = []
	for t in update_us:
		per_char.append(float(t) / n)
	per_char.sort()
	var out: Dictionary = {
		"renderer": "GPU" if renderer == Toon25DCharacter.Renderer.GPU else "NODES",
		"active": "GPU" if active == Toon25DCharacter.Renderer.GPU else "NODES",
		"count": n,
		"frames": update_us.size(),
		"us_per_char_median": _quantile(per_char, 0.5),
		"us_per_char_p90": _quantile(per_char, 0.9),
		"us_per_char_min": per_char[0],
		"update_us_per_frame": update_us,
		"fps_update": fps_update,
		"fps_static": fps_static,
		"create_us_per_char": create_us / n,
		"import_ms": import_ms,
		"shared_data": shared,
	}
	print("TOON25D_JSON ", JSON.stringify(out))
	for c in chars:
		remove_child(c)
		c.free()


func _quantile(sorted: Array, q: float) -> float:
	if sorted.is_empty():
		return NAN
	var at: float = q * (sorted.size() - 1)
	var lo: int = floori(at)
	var hi: int = mini(lo + 1, sorted.size() - 1)
	return lerpf(sorted[lo], sorted[hi], at - lo)


# Where the GPU renderer's advance() goes: the node's _update_gpu, piece by piece, copied
# here with a clock around each piece (the same calls in the same order; nothing watches the
# signals). Prints the mean us per character per frame of each piece and of the whole copy.
func _profile(template: Node3D, renderer: int, n: int, frames: int) -> void:
	var chars: Array = _crowd(template, renderer, n)
	var names: Array = [
		"advance_whole", "pose_time", "get_camera", "angles_math", "time_wrap",
		"set_shader_parameter", "has_connections", "billboard", "copy_whole",
	]
	var sums: Dictionary = {}
	for k in names:
		sums[k] = 0.0
	for f in range(frames + 5):
		_move_camera()
		var t0: int = Time.get_ticks_usec()
		for c in chars:
			c.advance(DELTA)
		var whole: int = Time.get_ticks_usec() - t0
		var parts: Dictionary = {}
		for k in names:
			parts[k] = 0
		var c0: int = Time.get_ticks_usec()
		for c in chars:
			_profiled_update(c, parts)
		parts["copy_whole"] = Time.get_ticks_usec() - c0
		parts["advance_whole"] = whole
		if f >= 5:  # first frames: caches
			for k in names:
				sums[k] += float(parts[k]) / n
		await RenderingServer.frame_post_draw
	var out: Dictionary = {"profile": true, "count": n, "frames": frames}
	for k in names:
		out[k] = sums[k] / frames
	# The bare cost of the clock itself, per reading pair (one piece).
	var t1: int = Time.get_ticks_usec()
	var dummy: int = 0
	for i in range(10000):
		dummy += Time.get_ticks_usec() - Time.get_ticks_usec()
	out["clock_pair_us"] = (Time.get_ticks_usec() - t1) / 10000.0
	print("TOON25D_JSON ", JSON.stringify(out))
	for c in chars:
		remove_child(c)
		c.free()


# toon25d_character.gd advance() -> update_view() -> _update_gpu(), with each piece timed
# into parts (us, summed over characters).
func _profiled_update(c: Toon25DCharacter, parts: Dictionary) -> void:
	var t: int = Time.get_ticks_usec()
	if c.pose_playing:
		c.pose_time += DELTA * c.pose_speed
	var t1: int = Time.get_ticks_usec()
	parts["pose_time"] += t1 - t
	var camera: Camera3D = c.get_camera()
	var t2: int = Time.get_ticks_usec()
	parts["get_camera"] += t2 - t1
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
	parts["angles_math"] += t3 - t2
	var data: Toon25DData = c.data
	var pt: float = c.pose_time
	if data.loop and data.duration > 0.0 and data.pose_times.size() > 1:
		pt = data.pose_times[0] + fposmod(pt - data.pose_times[0], data.duration)
	var v := Vector4(c.yaw, c.pitch, c.roll, pt)
	var smooth: bool = c.mode == Toon25DCharacter.Mode.SMOOTH
	var t4: int = Time.get_ticks_usec()
	parts["time_wrap"] += t4 - t3
	for m in c._gpu_materials:
		m.set_shader_parameter("view", v)
		m.set_shader_parameter("smooth_mode", smooth)
	var t5: int = Time.get_ticks_usec()
	parts["set_shader_parameter"] += t5 - t4
	var watched: bool = c.has_connections("view_computed") or c.has_connections("view_applied")
	var t6: int = Time.get_ticks_usec()
	parts["has_connections"] += t6 - t5
	var cam2: Camera3D = c.get_camera()
	if c.billboard and cam2 != null and c.character != null:
		var sc: Vector3 = c.global_transform.basis.get_scale()
		var cb: Basis = cam2.global_transform.basis.orthonormalized()
		c.character.global_transform = Transform3D(
			Basis(cb.x * sc.x, cb.y * sc.y, cb.z * sc.z), c.global_transform.origin
		)
	parts["billboard"] += Time.get_ticks_usec() - t6
	if watched:
		push_warning("bench_crowd4: a character's view signals are connected")
