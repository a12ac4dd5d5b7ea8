extends Node3D
# A picture for docs/godot.md, drawn by Godot 4.6 itself (tools/godot_screenshot.py): the job's
# characters side by side, each a Toon25DCharacter (GPU renderer, use_camera and billboard on)
# turned its own way, before a perspective camera. Prints "TOON25D_PNG 0 <base64 PNG>", then
# "TOON25D_DONE".

const Extension = preload("res://addons/toon25d/toon25d_gltf_extension.gd")
const CharacterScript = preload("res://addons/toon25d/toon25d_character.gd")

var _extension: GLTFDocumentExtension


func _ready() -> void:
	_extension = Extension.new()
	GLTFDocument.register_gltf_document_extension(_extension)
	var job: Dictionary = JSON.parse_string(FileAccess.get_file_as_string("res://job.json"))
	RenderingServer.set_default_clear_color(Color(0.93, 0.94, 0.96))
	var vp := SubViewport.new()
	vp.size = Vector2i(int(job["size"][0]), int(job["size"][1]))
	vp.msaa_3d = Viewport.MSAA_4X
	vp.own_world_3d = true
	vp.render_target_update_mode = SubViewport.UPDATE_ALWAYS
	add_child(vp)
	var cam := Camera3D.new()
	vp.add_child(cam)
	cam.look_at_from_position(_vec(job["eye"]), _vec(job["target"]), Vector3.UP)
	cam.fov = float(job["fov"])
	cam.current = true
	for ch in job["characters"]:
		var doc := GLTFDocument.new()
		var state := GLTFState.new()
		doc.append_from_buffer(FileAccess.get_file_as_bytes(ch["res"]), "", state)
		var c: Toon25DCharacter = CharacterScript.new()
		c.add_child(doc.generate_scene(state))
		c.pose_time = float(ch.get("time", 0.0))
		vp.add_child(c)
		c.position = _vec(ch["position"])
		c.rotation_degrees = Vector3(0.0, float(ch["turn"]), 0.0)
		c.scale = Vector3.ONE * float(ch.get("scale", 1.0))
	for i in range(4):
		await RenderingServer.frame_post_draw
	var img: Image = vp.get_texture().get_image()
	print("TOON25D_PNG 0 %s" % Marshalls.raw_to_base64(img.save_png_to_buffer()))
	print("TOON25D_DONE")


func _vec(a: Array) -> Vector3:
	return Vector3(float(a[0]), float(a[1]), float(a[2]))
