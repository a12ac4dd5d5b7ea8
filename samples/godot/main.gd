extends Node3D
## toon25d sample: two characters played from an orbiting camera.
##
## Drag with the mouse or use the arrow keys to orbit (it orbits by itself when
## left alone); Space switches both characters between smooth and limited mode;
## hold T to tint the robot (a view override: game code editing the computed
## view in the view_computed signal before it is applied, which is why the robot
## plays with the NODES renderer; the chick plays with the default, GPU).

const ORBIT_SPEED = 90.0  # degrees per second, arrow keys
const AUTO_SPEED = 20.0  # degrees per second, when left alone
const DRAG_SPEED = 0.4  # degrees per pixel

var orbit_yaw: float = 0.0
var orbit_pitch: float = 10.0
var idle: float = 0.0

@onready var pivot: Node3D = $Pivot
@onready var hud: Label = $HUD/Label
@onready var chick: Toon25DCharacter = $Chick
@onready var robot: Toon25DCharacter = $Robot


func _ready() -> void:
	robot.view_computed.connect(_on_robot_view_computed)


func _process(delta: float) -> void:
	var turn: float = Input.get_axis("ui_left", "ui_right")
	var tilt: float = Input.get_axis("ui_down", "ui_up")
	if turn != 0.0 or tilt != 0.0:
		idle = 0.0
	idle += delta
	if idle > 2.0:
		orbit_yaw += AUTO_SPEED * delta
	orbit_yaw += turn * ORBIT_SPEED * delta
	orbit_pitch = clampf(orbit_pitch + tilt * ORBIT_SPEED * delta, -89.0, 89.0)
	pivot.rotation_degrees = Vector3(-orbit_pitch, orbit_yaw, 0.0)
	hud.text = (
		"%s\n%s\nSpace: smooth/limited  arrows/drag: orbit  T: tint"
		% [_describe(chick), _describe(robot)]
	)


func _unhandled_input(event: InputEvent) -> void:
	if event is InputEventMouseMotion and (event.button_mask & MOUSE_BUTTON_MASK_LEFT) != 0:
		idle = 0.0
		orbit_yaw -= event.relative.x * DRAG_SPEED
		orbit_pitch = clampf(orbit_pitch + event.relative.y * DRAG_SPEED, -89.0, 89.0)
	elif event.is_action_pressed("ui_accept"):
		for c in [chick, robot]:
			c.mode = (
				Toon25DCharacter.Mode.LIMITED
				if c.mode == Toon25DCharacter.Mode.SMOOTH
				else Toon25DCharacter.Mode.SMOOTH
			)


func _describe(c: Toon25DCharacter) -> String:
	var mode_name: String = "smooth" if c.mode == Toon25DCharacter.Mode.SMOOTH else "limited"
	return (
		"%s: yaw %4.0f  pitch %4.0f  roll %4.0f  (%s)" % [c.name, c.yaw, c.pitch, c.roll, mode_name]
	)


# Game code may edit the view before it is applied: here, a red tint while T is held.
func _on_robot_view_computed(view: Dictionary) -> void:
	if not Input.is_physical_key_pressed(KEY_T):
		return
	for color in view["color"]:
		color[1] *= 0.5
		color[2] *= 0.5
