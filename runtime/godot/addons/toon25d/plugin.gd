@tool
extends EditorPlugin
## The toon25d editor plugin: registers the import extension that stores a toon25d
## file's view tables on the imported scene. The Toon25DCharacter node is a global
## class (class_name) and needs no registration.

const Extension = preload("toon25d_gltf_extension.gd")

var _extension: GLTFDocumentExtension


func _enter_tree() -> void:
	_extension = Extension.new()
	GLTFDocument.register_gltf_document_extension(_extension, true)


func _exit_tree() -> void:
	if _extension != null:
		GLTFDocument.unregister_gltf_document_extension(_extension)
		_extension = null
