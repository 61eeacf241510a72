"""CDPR rig model: geometry, kinematics (1.1)-(1.3), statics (1.11)/(3.1)-(3.2), tensegrity (1.7)-(1.10), dynamics."""
from pipeline.rig.geometry import GRAVITY, Rig, make_rig, rig_from_dict
from pipeline.rig.kinematics import cable_lengths, cable_vectors, rotation_rpy, structure_matrix

__all__ = ["GRAVITY", "Rig", "make_rig", "rig_from_dict", "rotation_rpy", "cable_vectors", "cable_lengths",
           "structure_matrix"]
