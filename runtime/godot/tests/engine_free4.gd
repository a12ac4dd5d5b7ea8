extends Node3D
# Godot 4.6 check (tests/test_godot4_engine.py): characters freed and others imported after
# them, with the addon's import extension registered, with both renderers. The extension used to
# ask GLTFState for part nodes Godot had already freed (ImporterMeshInstance3D replaced by
# MeshInstance3D); the next import after a free then crashed the web build ("null function").
# Prints "imported NAME" and "freed NAME" per step, then "TOON25D_DONE".

const Extension = preload("res://addons/toon25d/toon25d_gltf_extension.gd")
const CharacterScript = preload("res://addons/toon25d/toon25d_character.gd")

var _extension: GLTFDocumentExtension


func _ready() -> void:
	_extension = Extension.new()
	GLTFDocument.register_gltf_document_extension(_extension)
	var names: Array = JSON.parse_string(FileAccess.get_file_as_string("res://job.json"))["files"]
	for renderer in [Toon25DCharacter.Renderer.NODES, Toon25DCharacter.Renderer.GPU]:
		for n in names:
			var doc := GLTFDocument.new()
			var state := GLTFState.new()
			doc.append_from_buffer(FileAccess.get_file_as_bytes("res://%s.glb" % n), "", state)
			var c: Toon25DCharacter = CharacterScript.new()
			c.renderer = renderer
			c.add_child(doc.generate_scene(state))
			add_child(c)
			print("imported %s %d" % [n, c.active_renderer])
			await get_tree().process_frame
			remove_child(c)
			c.free()
			print("freed %s" % n)
			await get_tree().process_frame
	print("TOON25D_DONE")
