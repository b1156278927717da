"""The tracked subject: a kinematic chain with a skinned, triangulated body surface."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..mesh import orient_outward
from ..kinematics.chain import ChainPose, KinematicChain
from ..kinematics.skinning import Skin
from ..camera import Camera
from ..cloth import DrapeParams
from ..silhouette import ModelSilhouette, SilhouetteRenderer
from .skirt_model import ClothState, DrapedSkirt, SkirtModel

_DEFAULT_DRAPE = DrapeParams()  # the draping of poses asked for without one (tests, benches)


@dataclass
class PosedModel:
    """The model in one pose: what is projected and what the solver differentiates.

    Attributes:
        x: (P,) the pose vector.
        fk: its forward kinematics.
        vertices: (N + S, 3) posed world vertices, metres: the body's N, then the skirt's S particles.
        skin: the body's skin, or the body and the draped skirt bound to its hanging joints (same order).
        skirt: the draped skirt (None without one).
    """

    x: np.ndarray
    fk: ChainPose
    vertices: np.ndarray
    skin: Skin
    skirt: DrapedSkirt | None = None
    silhouettes: dict = field(default_factory=dict, repr=False)  # camera name -> ModelSilhouette
    masks: dict = field(default_factory=dict, repr=False)  # camera name -> (H, W) bool, when only masks were needed

    @property
    def cloth(self) -> ClothState | None:
        """The state the next draping continues from."""
        return ClothState.after(self.skirt)


@dataclass
class BodyModel:
    """What the tracker poses and projects.

    Attributes:
        skin: the body's vertices bound to ``skin.chain`` (rest positions, world metres).
        faces: (M, 3) triangles over the skin's vertices (re-wound consistently outwards on construction;
            ``faces_flipped`` counts the triangles that were turned).
        bone_of_joint: chain joint name -> the armature bone it drives (for baking).
        skirt: the skirt draped on every pose (paper §4), None for the body alone (``--no-cloth``).
        renderer: silhouettes of the body and the skirt as one mesh (the skirt's faces double-sided).
    """

    skin: Skin
    faces: np.ndarray
    bone_of_joint: dict[str, str]
    skirt: SkirtModel | None = None
    renderer: SilhouetteRenderer = field(init=False, repr=False)

    def __post_init__(self) -> None:
        # rims and back-face culling need outward normals; user meshes are often wound inconsistently
        self.faces, self.faces_flipped = orient_outward(self.skin.rest_vertices, np.asarray(self.faces, dtype=np.int64))
        faces, n = self.faces, self.skin.n_vertices
        double = np.zeros(len(faces), bool)
        if self.skirt is not None:
            skirt_faces = self.skirt.grid.faces() + n
            faces = np.concatenate([faces, skirt_faces])
            double = np.concatenate([double, np.ones(len(skirt_faces), bool)])
            n += self.skirt.n_particles
        # masks and rims of the posed model; the edge topology is built once here
        self.renderer = SilhouetteRenderer(faces, n, rim_tolerance=0.75, cull_backfaces=True, name=self.skin.name,
                                           double_sided=double)
        self._last: tuple[bytes, ClothState | None, DrapeParams, PosedModel] | None = None
        self._body_masks: tuple[bytes, dict[str, np.ndarray]] = (b"", {})  # pose -> camera name -> mask
        self._covered: tuple[DrapeParams, np.ndarray] | None = None

    @property
    def chain(self) -> KinematicChain:
        return self.skin.chain

    @cached_property
    def root_bound(self) -> np.ndarray:
        """(N,) bool: body vertices bound mostly (blend weight >= 1/2) to the chain's root joint: the pelvis and
        what moves rigidly with it (core.rig.skin adds the weights of the bones of the pelvis's segment, such
        as the spine, to the pelvis)."""
        skin = self.skin  # KinematicChain orders its joints depth-first from the root: the root is joint 0
        return np.where(skin.influence_joints == 0, skin.influence_weights, 0.0).sum(axis=1) >= 0.5

    def covered(self, drape: DrapeParams | None = None) -> np.ndarray:
        """(N,) bool: body vertices the skirt draped (with ``drape``, default ``DrapeParams()``) on the rest pose
        covers (core.tracker.skirt_model.SkirtModel.covers; all False without a skirt). The images show cloth
        there; where the draped skirt's coarse faces or its different shape let such a vertex show on the model's
        outline, it is matched to the real cloth's. Remembered for the last ``drape``."""
        if self.skirt is None:
            return np.zeros(self.skin.n_vertices, bool)
        drape = _DEFAULT_DRAPE if drape is None else drape
        if self._covered is None or self._covered[0] is not drape:
            fk, V = self.posed(self.chain.rest_pose())
            rest = self.skirt.drape(fk, V, drape).result.draped_local
            self._covered = (drape, self.skirt.covers(self.skin.rest_vertices, rest))
        return self._covered[1]

    def posed(self, x: np.ndarray) -> tuple[ChainPose, np.ndarray]:
        """Forward kinematics of pose ``x`` and the (N, 3) posed vertices, metres."""
        fk = self.chain.forward(x)
        return fk, self.skin.pose_points(fk)

    def pose(self, x: np.ndarray, cloth: ClothState | None = None, drape: DrapeParams | None = None) -> PosedModel:
        """The model posed at ``x``, the skirt draped on it (with ``drape``, default ``DrapeParams()``; the tracker
        gives ``TrackerSettings.cloth``) continuing from ``cloth`` (wind, warm start).

        The last call is remembered: asking again for the same pose, state and draping costs nothing.
        """
        x = np.asarray(x, dtype=np.float64)
        key = x.tobytes()
        drape = _DEFAULT_DRAPE if drape is None else drape
        if self._last is not None and self._last[0] == key:
            if self._last[1] is cloth and self._last[2] is drape:
                return self._last[3]
            last = self._last[3]  # the same pose, another cloth state: the body is posed already
            fk, V = last.fk, last.vertices[:self.skin.n_vertices]
        else:
            fk, V = self.posed(x)
        if self.skirt is None:
            out = PosedModel(x.copy(), fk, V, self.skin)
        else:
            draped = self.skirt.drape(fk, V, drape, cloth.wind if cloth else None, cloth.start if cloth else None)
            out = PosedModel(x.copy(), fk, np.concatenate([V, draped.points]),
                             Skin.concatenate([self.skin, draped.skin], name=self.skin.name), draped)
        self._last = (key, cloth, drape, out)
        return out

    def silhouette(self, posed: PosedModel, camera: Camera) -> ModelSilhouette:
        """The posed model's mask and rim in ``camera`` (rendered once per pose and camera)."""
        out = posed.silhouettes.get(camera.name)
        if out is None or out.mask.shape != (camera.size[1], camera.size[0]):
            out = posed.silhouettes[camera.name] = self.renderer.render(posed.vertices, camera)
        return out

    def mask(self, posed: PosedModel, camera: Camera) -> np.ndarray:
        """The posed model's (H, W) bool mask in ``camera`` (from its silhouette when rendered already)."""
        shape = (camera.size[1], camera.size[0])
        sil = posed.silhouettes.get(camera.name)
        if sil is not None and sil.mask.shape == shape:
            return sil.mask
        out = posed.masks.get(camera.name)
        if out is None or out.shape != shape:
            if self.skirt is None:
                out = self.renderer.render_mask(posed.vertices, camera)
            else:  # the body's part is kept per pose: wind trials re-drape the skirt on the same body
                out = self._body_mask(posed, camera) | self.renderer.render_mask(
                    posed.vertices, camera, slice(len(self.faces), None))
            posed.masks[camera.name] = out
        return out

    def _body_mask(self, posed: PosedModel, camera: Camera) -> np.ndarray:
        """(H, W) bool mask of the body's faces alone at ``posed.x`` (remembered for the last pose)."""
        key = posed.x.tobytes()
        if self._body_masks[0] != key:
            self._body_masks = (key, {})
        out = self._body_masks[1].get(camera.name)
        if out is None or out.shape != (camera.size[1], camera.size[0]):
            out = self._body_masks[1][camera.name] = self.renderer.render_mask(
                posed.vertices, camera, slice(0, len(self.faces)))
        return out

    def rest_centroid(self) -> np.ndarray:
        """(3,) centroid of the rest vertices, metres."""
        return self.skin.rest_vertices.mean(axis=0)
