"""Twists, kinematic trees and skinning (paper §2.1, eqs. 1-8). Pure numpy."""

from .chain import ChainPose, Joint, KinematicChain, KinematicsError, PoseVector
from .skinning import Skin
from .twist import (exp_se3, exp_so3, hat_se3, hat_so3, log_se3, log_so3, rotation_twist,
                    so3_left_jacobian, vee_se3, vee_so3)

__all__ = [
    "ChainPose", "Joint", "KinematicChain", "KinematicsError", "PoseVector", "Skin",
    "exp_se3", "exp_so3", "hat_se3",
    "hat_so3", "log_se3", "log_so3", "rotation_twist", "so3_left_jacobian", "vee_se3", "vee_so3",
]
