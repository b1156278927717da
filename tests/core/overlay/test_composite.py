"""core/overlay/composite.py: alpha blend of a render, the coverage mask, the outline."""

from __future__ import annotations

import numpy as np
import pytest

from drapecap.core.overlay.composite import MASK_COVERAGE, composite_render

from .conftest import SIZE, pinhole

W, H = SIZE


def footage(value: int = 100) -> np.ndarray:
    return np.full((H, W, 3), value, np.uint8)


def render(alpha: np.ndarray, rgb=(255, 0, 0)) -> np.ndarray:
    out = np.zeros((H, W, 4), np.uint8)
    out[..., :3] = rgb
    out[..., 3] = alpha
    return out


class TestCompositeRender:
    def test_blend_and_coverage_threshold(self):
        alpha = np.zeros((H, W), np.uint8)
        alpha[20:40, 30:60] = 255
        alpha[50, 10], alpha[50, 11] = 128, 127
        view = composite_render(footage(), render(alpha), pinhole(), None, alpha=0.5, outline=None)
        assert np.array_equal(view.image[30, 45], [178, 50, 50])      # 0.5 * 100 + 0.5 * 255 rounds to 178 (177.5)
        assert np.array_equal(view.image[5, 5], [100, 100, 100])
        assert view.mask[50, 10] and not view.mask[50, 11] and MASK_COVERAGE == 0.5
        assert view.mask.sum() == 20 * 30 + 1
        # partial coverage mixes by coverage: 100 * (1 - 0.5 * 128/255) + 0.5 * 255 * 128/255
        assert view.image[50, 10, 0] == round(100 * (1 - 0.5 * 128 / 255) + 0.5 * 128)

    def test_outline_is_drawn_on_the_mask_border(self):
        alpha = np.zeros((H, W), np.uint8)
        alpha[20:40, 30:60] = 255
        view = composite_render(footage(), render(alpha), pinhole(), None, alpha=0.5, outline=(0, 255, 0))
        assert np.array_equal(view.image[20, 45], [0, 255, 0]) and not np.array_equal(view.image[30, 45], [0, 255, 0])

    def test_distortion_moves_the_render(self):
        cam = pinhole(dist=(-0.3, 0.0, 0.0, 0.0))
        from drapecap.core.overlay.lens import distortion_maps, overscan_camera

        over, pad = overscan_camera(cam)
        alpha = np.zeros((over.size[1], over.size[0]), np.uint8)
        alpha[pad + 35: pad + 46, :] = 255                 # ideal rows 35..45 around the principal point row 40
        alpha[pad + 60: pad + 71, :] = 255                 # ideal rows 60..70
        rgba = np.zeros((*alpha.shape, 4), np.uint8)
        rgba[..., 3] = alpha
        view = composite_render(footage(), rgba, cam, distortion_maps(cam, pad), outline=None)
        centre, border = np.nonzero(view.mask[:, 50])[0], np.nonzero(view.mask[:, 0])[0]
        assert centre[centre < 50].tolist() == list(range(35, 46))   # through the principal point: unmoved
        assert border[border > 50].mean() < centre[centre > 50].mean() - 1  # barrel: pulled in at the border

    @pytest.mark.parametrize("bad, what", [(np.zeros((H, W, 3), np.uint8), "render must be"),
                                           (np.zeros((H, W + 1, 4), np.uint8), "after distortion")])
    def test_bad_render_names_the_camera(self, bad, what):
        with pytest.raises(ValueError, match=f"camera 'cam_a': .*{what}"):
            composite_render(footage(), bad, pinhole(), None)
