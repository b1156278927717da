"""The names of DrapeCap's custom properties on Blender objects (``obj[name]``), in one place.

Every reader and writer uses these constants; the strings are stored in users' .blend files, so they
never change.
"""

from __future__ import annotations

# ---- camera objects: the full OpenCV model (Blender's camera has no distortion, one resolution per scene)
CAMERA_NAME = "drapecap_camera"  # the calibration's camera name (the object may be renamed)
CAMERA_K = "drapecap_K"  # (9,) row-major 3x3 intrinsic matrix, pixels
CAMERA_DIST = "drapecap_dist"  # OpenCV distortion coefficients
CAMERA_SIZE = "drapecap_size"  # (width, height) of the calibrated image, pixels
CAMERA_FISHEYE = "drapecap_fisheye"  # bool: OpenCV's fisheye model
CAMERA_R = "drapecap_R"  # (9,) row-major world -> camera rotation, exact (matrix_world is single precision)
CAMERA_T = "drapecap_t"  # (3,) world -> camera translation, metres
CAMERA_PIXEL_ASPECT = "drapecap_pixel_aspect"  # (x, y) the camera's own render pixel aspect
CAMERA_SOURCE = "drapecap_source"  # absolute path of the calibration file the camera was imported from

# ---- camera objects: footage
FOOTAGE = "drapecap_footage"  # video file or image-sequence folder ("//" relative to the .blend)
FOOTAGE_OFFSET = "drapecap_offset"  # footage frame shown at scene frame 1 (0: the first)
BACKGROUND = "drapecap_background"  # clean background plate image ("//" relative to the .blend)

# ---- the tracked armature, keyed on every tracked frame
CONFIDENCE = "drapecap_confidence"  # the tracker's confidence in the frame's fit, 0..1
SILHOUETTE_ERROR = "drapecap_silhouette_error"  # 1 - mean silhouette IoU over the views
WIND_HEADING = "drapecap_wind_heading"  # degrees in the pelvis frame: 0 towards the back, 90 the right
WIND_FORCE = "drapecap_wind_force"  # degrees of swing (0: no wind)

# ---- the tracked skirt mesh
DISABLED_MODIFIERS = "drapecap_disabled_modifiers"  # ", "-joined names of deformers switched off for the cache

# ---- synthetic subjects (sample_scenes): what the generator made them from
SUBJECT = "drapecap_subject"  # bool on the armature: made by the generator
SUBJECT_MEASURE_PREFIX = "drapecap_"  # + each Anthropometry field, metres, on the armature
SKIRT_RINGS = "drapecap_rings"  # rings of the generated skirt mesh's grid
SKIRT_COLUMNS = "drapecap_columns"  # columns of the generated skirt mesh's grid


def key_path(name: str) -> str:
    """The F-curve data path of custom property ``name`` (``'["drapecap_confidence"]'``)."""
    return f'["{name}"]'
