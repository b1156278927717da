"""The subject model from armature data (pure numpy): bone roles, kinematic chain, skin, pose bones."""

from .armature import ArmatureData, Bone, bone_rest_matrix
from .bone_map import load_bone_map, save_bone_map
from .errors import RigError
from .frame import BodyFrame, body_frame
from .names import NameParts, parse_bone_name
from .pose_bones import bone_locals, pose_from_bone_matrices, posed_matrices, written_bones
from .roles import ROLES, find_roles
from .skin import SkinnedMesh, joint_weights, subject_skin
from .subject_chain import DOF_NAMES, LIMITS_DEG, SubjectChain, build_subject_chain

__all__ = ["ArmatureData", "Bone", "BodyFrame", "DOF_NAMES", "LIMITS_DEG", "NameParts", "ROLES", "RigError",
           "SkinnedMesh", "SubjectChain", "body_frame", "bone_locals", "bone_rest_matrix", "build_subject_chain",
           "find_roles", "joint_weights", "load_bone_map", "parse_bone_name", "pose_from_bone_matrices",
           "posed_matrices", "save_bone_map", "subject_skin", "written_bones"]
