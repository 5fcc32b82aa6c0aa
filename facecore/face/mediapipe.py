"""MediaPipe Face Mesh numbering: named groups of its 468 points and the 68-point map.

The lists are MediaPipe's documented ones (``face_mesh_connections.py``: FACEMESH_LIPS,
FACEMESH_LEFT_EYE / RIGHT_EYE, *_EYEBROW, FACEMESH_FACE_OVAL, FACEMESH_NOSE), written as
ordered contours. "right" and "left" are the person's own (MediaPipe's convention too):
point 33 is the right eye's outer corner, on the left of a front picture, at -X in the
project frame. Contours of an eye run from its outer to its inner corner; lip contours from
the right corner to the left one.
"""
from __future__ import annotations

from types import MappingProxyType

import numpy as np

N_POINTS = 468

_GROUPS = {
    "right_upper_lid": [33, 246, 161, 160, 159, 158, 157, 173, 133],
    "right_lower_lid": [33, 7, 163, 144, 145, 153, 154, 155, 133],
    "left_upper_lid": [263, 466, 388, 387, 386, 385, 384, 398, 362],
    "left_lower_lid": [263, 249, 390, 373, 374, 380, 381, 382, 362],
    "right_eye_corners": [33, 133],          # outer, inner
    "left_eye_corners": [263, 362],
    "right_brow": [70, 63, 105, 66, 107],    # upper edge, outer to inner
    "right_brow_lower": [46, 53, 52, 65, 55],
    "left_brow": [300, 293, 334, 296, 336],
    "left_brow_lower": [276, 283, 282, 295, 285],
    "outer_upper_lip": [61, 185, 40, 39, 37, 0, 267, 269, 270, 409, 291],
    "outer_lower_lip": [61, 146, 91, 181, 84, 17, 314, 405, 321, 375, 291],
    "inner_upper_lip": [78, 191, 80, 81, 82, 13, 312, 311, 310, 415, 308],
    "inner_lower_lip": [78, 95, 88, 178, 87, 14, 317, 402, 318, 324, 308],
    "mouth_corners": [61, 291],              # right, left (outer lip contour)
    "inner_mouth_corners": [78, 308],
    "nose_tip": [4],                         # the pronasale: the canonical face's most forward point
    "nose_bridge": [168, 6, 197, 195, 5],    # nasion down to above the tip
    "nostrils": [98, 97, 2, 326, 327],       # right ala, right nostril, subnasale, left nostril, left ala
    "subnasale": [2],
    "nasion": [168],
    "chin": [199],                           # the pogonion: the chin's most forward point
    "menton": [152],                         # the lowest point of the chin
    "jaw_line": [234, 93, 132, 58, 172, 136, 150, 149, 176, 148, 152,
                 377, 400, 378, 379, 365, 397, 288, 361, 323, 454],
    "face_oval": [10, 338, 297, 332, 284, 251, 389, 356, 454, 323, 361, 288, 397, 365, 379, 378, 400, 377,
                  152, 148, 176, 149, 150, 136, 172, 58, 132, 93, 234, 127, 162, 21, 54, 103, 67, 109],
}

GROUPS = MappingProxyType({name: np.array(index, dtype=np.int64) for name, index in _GROUPS.items()})
for _index in GROUPS.values():
    _index.setflags(write=False)

# A published MediaPipe -> 68-point (Multi-PIE / dlib / iBUG) correspondence, 0-based: the
# "MediaPipe 468 landmark to dlib 68 landmark maps" table (LM68_FACE, LM68_EYEBROW_*, LM68_NOSE_*,
# LM68_EYE_*, LM68_MOUTH_*), one Face Mesh point for each of the 68. Its jaw is 17 face-oval
# points spaced from ear to ear (face_alignment-style conversions share it), its right eye's
# outer corner the lid ring's 130 (beside 33). Against ICT FaceKit's own 68 points it measured
# closer than PeizhiYan's mediapipe2dlib table (jaw 127, 234, 93, 132/58, ..., means of pairs) on
# the neutral and on each of ICT's three identities: 5.3 / 5.1 / 5.4 / 5.5 % of the interocular
# against 5.7 / 5.4 / 6.0 / 5.9 (tests/core/test_landmarks.py).
MULTIPIE_68 = (
    (127,), (234,), (132,), (58,), (172,), (150,), (149,), (148,), (152,), (377,), (378,), (379,),
    (397,), (288,), (361,), (454,), (356,),                           # 0-16 jaw, right to left
    (70,), (63,), (105,), (66,), (107,),                              # 17-21 right brow
    (336,), (296,), (334,), (293,), (300,),                           # 22-26 left brow
    (168,), (197,), (5,), (4,),                                       # 27-30 bridge to tip
    (98,), (97,), (2,), (326,), (327,),                               # 31-35 nose base
    (130,), (160,), (158,), (133,), (153,), (144,),                   # 36-41 right eye
    (362,), (385,), (387,), (263,), (373,), (380,),                   # 42-47 left eye
    (61,), (39,), (37,), (0,), (267,), (269,), (291,),                # 48-54 outer upper lip
    (321,), (314,), (17,), (84,), (91,),                              # 55-59 outer lower lip
    (78,), (82,), (13,), (312,), (308,),                              # 60-64 inner upper lip
    (317,), (14,), (87,),                                             # 65-67 inner lower lip
)
MULTIPIE_PAIRS = np.array([(c[0], c[-1]) for c in MULTIPIE_68], dtype=np.int64)  # (68, 2): mean of the two

