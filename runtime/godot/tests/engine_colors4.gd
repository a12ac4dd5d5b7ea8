extends Node3D
# Godot 4.6 check of vertex colors (COLOR_0) for the toon25d addon
# (tests/test_vertex_colors_godot4.py): what the import gives each part and pictures
# drawn by both renderers, in one engine run.
#
# The job (res://job.json) is engine_render4.gd's: {"size", "background", "files": [{"name",
# "res", "center", "half", "renderers", "views"}]}. Per file and renderer one
# Toon25DCharacter (use_camera off, no billboard) in a SubViewport with an orthographic camera
# over the square of half size `half` around `center`, drawn at every view: each image is
# printed as "TOON25D_PNG <shot> <base64 PNG>". Per file and renderer, before its pictures, a
# "TOON25D_JSON" line {"parts_of", "renderer", "parts": [...]} says per part: with NODES,
# whether its imported mesh has vertex colors ("mesh_colors": the first and last as
# [r, g, b, a], or null) and whether its own material copy uses them as albedo
# ("vertex_color_albedo"); with GPU, whether the data has them ("data_colors") and the GPU
# mesh's color array size. Then, per file of the job's "broken" list ({"name", "res"}), a
# "TOON25D_JSON" line {"broken", "message"}: why Toon25DData refuses it ("" if it does not).
# Then "TOON25D_DONE".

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
			print("TOON25D_JSON ", JSON.stringify(_parts_report(c, f["name"])))
			for v in f["views"]:
				c.yaw = v["angles"][0]
				c.pitch = v["angles"][1]
				c.roll = v["angles"][2]
				c.pose_time = v["time"]
				c.mode = (
					Toon25DCharacter.Mode.SMOOTH if v["smooth"] else Toon25DCharacter.Mode.LIMITED
				)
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
	for b in job.get("broken", []):
		var got: Variant = Toon25DData.from_file(b["res"])
		var message: String = got if got is String else ""
		print("TOON25D_JSON ", JSON.stringify({"broken": b["name"], "message": message}))
	print("TOON25D_DONE")


# What each part has for vertex colors, as the renderer playing it sees them.
func _parts_report(c: Toon25DCharacter, file_name: String) -> Dictionary:
	var parts: Array = []
	if c.active_renderer == Toon25DCharacter.Renderer.GPU:
		var arrays: Array = c.gpu_mesh.mesh.surface_get_arrays(0)
		var colors: Variant = arrays[Mesh.ARRAY_COLOR]
		for i in range(c.data.part_count()):
			parts.append({"data_colors": c.data.part_vertex_colors[i] != 0})
		return {
			"parts_of": file_name,
			"renderer": c.active_renderer,
			"parts": parts,
			"gpu_mesh_colors": colors.size() if colors is PackedColorArray else 0,
			"gpu_mesh_vertices": c.data.mesh_rest.size(),
		}
	var binding: Dictionary = c.get("_binding")
	for i in range(binding["parts"].size()):
		var node: Node = binding["parts"][i]
		var mesh: Mesh = node.get("mesh")
		var ends: Variant = null
		var arrays: Array = mesh.surface_get_arrays(0)
		var colors: Variant = arrays[Mesh.ARRAY_COLOR]
		if colors is PackedColorArray and colors.size() > 0:
			ends = [_rgba(colors[0]), _rgba(colors[colors.size() - 1])]
		var material: Variant = binding["materials"][i]
		var uses: bool = material is BaseMaterial3D and material.vertex_color_use_as_albedo
		var srgb: bool = material is BaseMaterial3D and material.vertex_color_is_srgb
		(
			parts
			. append(
				{
					"mesh_colors": ends,
					"vertex_color_albedo": uses,
					"vertex_color_is_srgb": srgb,
					"own_material": material != null and node.get("material_override") == material,
				}
			)
		)
	return {"parts_of": file_name, "renderer": c.active_renderer, "parts": parts}


func _rgba(c: Color) -> Array:
	return [c.r, c.g, c.b, c.a]
