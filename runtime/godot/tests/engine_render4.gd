extends Node3D
# Godot 4.6 render check for the toon25d addon (tests/test_godot4_engine.py): pictures of
# characters drawn by Godot itself, to compare in pixels with the project's own renderer.
#
# The job (res://job.json): {"size": [w, h], "background": [r, g, b], "files": [{"name",
# "res", "center": [x, y], "half", "renderers": [0 GPU and/or 1 NODES], "views": [{"angles",
# "time", "smooth"}]}]}. One SubViewport of that size with an orthographic camera looking
# down -Z at a square of half size `half` around `center`; per file and renderer one
# Toon25DCharacter (use_camera off, no billboard: the drawing faces the camera) drawn at
# every view; each image is printed as "TOON25D_PNG <shot> <base64 PNG>", shots numbered
# file by file, renderer by renderer, view by view. Then "TOON25D_DONE".

const Extension = preload("res://addons/toon25d/toon25d_gltf_extension.gd")
const CharacterScript = preload("res://addons/toon25d/toon25d_character.gd")


func _ready() -> void:
	var job: Dictionary = JSON.parse_string(FileAccess.get_file_as_string("res://job.json"))
	GLTFDocument.register_gltf_document_extension(Extension.new())
	var bg: Array = job["background"]
	RenderingServer.set_default_clear_color(Color(bg[0], bg[1], bg[2], 1.0))
	var vp := SubViewport.new()
	vp.size = Vector2i(int(job["size"][0]), int(job["size"][1]))
	vp.own_world_3d = true
	vp.render_target_update_mode = SubViewport.UPDATE_ALWAYS
	add_child(vp)
	var cam := Camera3D.new()
	cam.projection = Camera3D.PROJECTION_ORTHOGONAL
	cam.keep_aspect = Camera3D.KEEP_HEIGHT
	cam.near = 0.1
	cam.far = 20.0
	vp.add_child(cam)
	cam.current = true
	var n: int = 0
	for f in job["files"]:
		var bytes: PackedByteArray = FileAccess.get_file_as_bytes(f["res"])
		cam.size = 2.0 * float(f["half"])
		cam.position = Vector3(float(f["center"][0]), float(f["center"][1]), 10.0)
		for renderer in f["renderers"]:
			var c: Toon25DCharacter = CharacterScript.new()
			c.renderer = int(renderer)
			c.use_camera = false
			c.billboard = false
			c.pose_playing = false
			c.update_mode = Toon25DCharacter.UpdateMode.MANUAL
			var doc := GLTFDocument.new()
			var state := GLTFState.new()
			doc.append_from_buffer(bytes, "", state)
			c.add_child(doc.generate_scene(state))
			vp.add_child(c)
			for v in f["views"]:
				c.yaw = v["angles"][0]
				c.pitch = v["angles"][1]
				c.roll = v["angles"][2]
				c.pose_time = v["time"]
				c.mode = Toon25DCharacter.Mode.SMOOTH if v["smooth"] else Toon25DCharacter.Mode.LIMITED
				c.update_view()
				await RenderingServer.frame_post_draw
				await RenderingServer.frame_post_draw
				var img: Image = vp.get_texture().get_image()
				print("TOON25D_PNG %d %s" % [n, Marshalls.raw_to_base64(img.save_png_to_buffer())])
				var info: Dictionary = {"shot": n, "file": f["name"], "renderer": c.active_renderer}
				print("TOON25D_JSON ", JSON.stringify(info))
				n += 1
			vp.remove_child(c)
			c.free()
	print("TOON25D_DONE")
