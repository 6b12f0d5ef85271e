"""Names and published numbers of the BarrettHand BH8-282.

Every number names its source. Lengths in metres, angles in radians, masses in
kilograms. Sources:

- [BH-DH]   Barrett BH8-series manual / Barrett wiki, D-H table of the fingers:
            Aw = 25 mm, A1 = 50 mm, A2 = 70 mm, A3 = 50 mm, Dw = 76 mm, D3 = 9.5 mm,
            r = [-1, 1, 0], j = [1, 1, -1], Phi2 = 0, Phi3 = 42 deg.
- [BH-MAN]  Barrett manual: spread 0-180 deg, proximal 0-140 deg, distal follows the
            proximal at 1/3 until the TorqueSwitch breaks away.
- [BH-WIKI] Barrett wiki: motor to proximal 125:1, motor to distal 375:1; one finger
            about 179 g, base about 370-390 g; 2 kg active load per finger; the distal
            strain gauge's range +-1 N m, "2 kg at finger tip is about 20 N @ 5 cm"
            (support.barrett.com/wiki/Hand/280/SystemComponentList).
- [ROS]     barrett_hand_description bh282.urdf.xacro: distal 0-0.84 rad, spread 0-pi.
- [GRASPIT] GraspIt! Barrett.xml: distal = proximal / 3 + 40 deg offset.
"""

import numpy as np

# --- D-H parameters [BH-DH] (Craig's modified convention: a_{i-1}, alpha_{i-1}, d_i, theta_i)
AW_M = 0.025  # lateral offset of the F1/F2 spread axes from the palm centre
A1_M = 0.050  # spread axis to proximal (flex) axis
A2_M = 0.070  # proximal link: proximal axis to distal axis
A3_M = 0.050  # distal link: distal axis to fingertip
DW_M = 0.076  # wrist plane to the plane of the proximal axes
PALM_FACE_BELOW_WRIST_M = DW_M - 0.004  # the palm's face, 4 mm below the plane of the proximal axes
D3_M = 0.0095  # fingertip offset to the palmar side of the distal link
PHI3_RAD = np.deg2rad(42.0)  # distal rest angle relative to the proximal link
FINGER_R = (-1, 1, 0)  # r_k: spread-axis side (F3 has no spread joint)
FINGER_J = (1, 1, -1)  # j_k: F1, F2 point to -y at spread 0, F3 to +y

# --- joint ranges [BH-MAN], [ROS]
SPREAD_RANGE_RAD = (0.0, np.pi)
PROXIMAL_RANGE_RAD = (0.0, np.deg2rad(140.0))
DISTAL_RANGE_RAD = (0.0, 0.84)
DISTAL_RATIO = 1.0 / 3.0  # 125:1 vs 375:1 [BH-WIKI]

# --- masses [BH-WIKI]: finger 179 g split over knuckle / proximal / distal,
# palm (base) 380 g; whole hand 0.380 + 3 * 0.179 = 0.917 kg.
PALM_MASS_KG = 0.380
KNUCKLE_MASS_KG = 0.050
PROXIMAL_MASS_KG = 0.075
DISTAL_MASS_KG = 0.054

# --- link cross-section (Barrett fingers are about 25 mm wide, 20 mm thick)
FINGER_HALF_WIDTH_M = 0.0125
PROXIMAL_HALF_THICK_M = 0.010
DISTAL_HALF_THICK_M = 0.008
PALM_HALF_SIZE_M = (0.045, 0.060, 0.034)  # palm box around the knuckles

# --- drive. Torques are the motor's, in proximal-equivalent N m (the distal joint gets 3x
# through its 375:1 effective gear). Two published figures set them [BH-WIKI]: a 2 kg active
# load per finger, and the distal strain gauge's range of +-1 N m, "2 kg at the fingertip is
# about 20 N at 5 cm". So the motor stalls at 2 kg on the tip of a straight finger
# (19.6 N x 0.109 m, proximal axis to tip with the distal at its 42 deg rest, = 2.14 N m,
# rounded to 2.2), and the TorqueSwitch breaks away 1/3 N m below the stall, so that a finger whose proximal link
# has stopped still closes its distal with 3 x 1/3 = 1 N m, the gauge's 2 kg at 5 cm.
# Until 2026-12-15, 63a3519 mogx used 0.6 / 0.4 N m, a quarter of this: 5 N at the tip, too weak for a
# claw to close through a pile of blocks (docs/journal.md, "The finger drive").
FINGER_STALL_NM = 2.2
BREAKAWAY_NM = FINGER_STALL_NM - 1.0 / 3.0
SPREAD_STALL_NM = 1.0
# Contact time constant of the links (s): MuJoCo's default, softer than the objects' 0.004
HAND_SOLREF_S = 0.02
MOTOR_KP_NM_PER_RAD = 6.0  # servo stiffness of the finger motor, proximal-equivalent
MOTOR_ARMATURE = 2e-4  # reflected rotor inertia, kg m^2 (small: the gear is 125:1)

# --- names (ROS convention)
FINGERS = (1, 2, 3)
SPREAD_JOINTS = ("bh_j11", "bh_j21")
PROXIMAL_JOINTS = ("bh_j12", "bh_j22", "bh_j32")
DISTAL_JOINTS = ("bh_j13", "bh_j23", "bh_j33")
#: The 8 joint angles stored per grasp, in this order.
HAND_JOINTS = SPREAD_JOINTS + PROXIMAL_JOINTS + DISTAL_JOINTS
MOTOR_JOINTS = ("bh_f1_motor", "bh_f2_motor", "bh_f3_motor")
FINGER_ACTUATORS = ("bh_f1", "bh_f2", "bh_f3")
SPREAD_ACTUATOR = "bh_spread"
TIP_SITES = ("bh_f1_tip", "bh_f2_tip", "bh_f3_tip")
PALM_BODY = "bh_palm"
PALM_GEOM = "bh_palm_geom"
TACTILE_PREFIX = "bh_tactile_"  # + pad + cell: bh_tactile_palm_00 ... bh_tactile_f3_tip_23
FINGER_LINKS = ("knuckle", "proximal", "distal")  # from the palm out


def finger_prefix(k: int) -> str:
    """The names of finger k's bodies, geoms, sites and actuator begin with this."""
    return f"bh_f{k}_"


def link_geom(k: int, link: str) -> str:
    """The collision geom of finger k's link (one of FINGER_LINKS)."""
    return f"{finger_prefix(k)}{link}_geom"
TACTILE_GRID = (4, 6)  # 24 cells a pad
STRAIN_SENSORS = ("bh_f1_strain", "bh_f2_strain", "bh_f3_strain")
