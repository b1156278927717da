"""Segmentation -> contour -> rim correspondences on a rendered sphere moved between two poses."""

import numpy as np

from drapecap.core.camera import Camera
from drapecap.core.correspondence.contour_points import level_set_contour
from drapecap.core.correspondence.rim_matching import match_rim_to_contour
from drapecap.core.correspondence.silhouette_metrics import mask_iou, silhouette_error
from drapecap.core.segmentation.levelset import segment
from drapecap.core.silhouette.silhouette_renderer import SilhouetteRenderer

from ..silhouette.conftest import icosphere


class TestMatchRimToContourOnSegmentation:
    def test_correspondences_recover_the_motion(self):
        K = np.array([[800.0, 0, 319.5], [0, 800.0, 239.5], [0, 0, 1]])
        cam = Camera("axis", K, np.zeros(5), np.eye(3), np.array([0.0, 0.0, 4.0]), (640, 480))
        v_model, f = icosphere(4, 0.5, (0.0, 0.0, 0.0))
        v_true = v_model + [0.03, 0.0, 0.0]                      # 6 px to the right in the image
        rend = SilhouetteRenderer(f, len(v_model))
        model = rend.render(v_model, cam)
        truth = rend.render(v_true, cam).mask
        rng = np.random.default_rng(5)
        img = np.empty((480, 640, 3))
        img[:] = (110, 115, 120)
        img[truth] = (150, 110, 90)
        img = np.clip(img + rng.normal(0, 6, img.shape), 0, 255).astype(np.uint8)

        seg = segment(img, model.mask, name="axis")
        assert mask_iou(seg.mask, truth) > 0.98
        corr = match_rim_to_contour(model.rim.vertex_ids, model.rim.uv, level_set_contour(seg.phi))
        fwd = corr.subset(corr.direction == 0)
        rel = fwd.model_uv - [319.5, 239.5]
        side = np.abs(rel[:, 1]) < 0.2 * np.abs(rel[:, 0])            # left and right extremes
        assert side.sum() >= 6
        # expected: nearest point on the moved outline circle (radius r, centre 6 px to the right)
        r = np.linalg.norm(model.rim.uv - [319.5, 239.5], axis=1).mean()
        to_c2 = fwd.model_uv[side] - [319.5 + 800.0 * 0.03 / 4.0, 239.5]
        dist = np.linalg.norm(to_c2, axis=1)
        expected = to_c2 / dist[:, None] * (r - dist)[:, None]
        normal = rel[side] / np.linalg.norm(rel[side], axis=1)[:, None]
        err = np.abs(np.einsum("ij,ij->i", fwd.target_uv[side] - fwd.model_uv[side] - expected, normal))
        print(f"\nnormal displacement error: mean {err.mean():.2f} px, max {err.max():.2f} px")
        assert err.max() < 1.0 and err.mean() < 0.5          # the pixelised outline staircase is ±0.5 px
        assert (fwd.weights > 0).all()
        # the silhouette error prefers the true pose
        assert silhouette_error([truth], [seg.mask]) < 0.5 * silhouette_error([model.mask], [seg.mask])
