"""The silhouette tracker (paper §2.4 and §4): per frame, alternate segmentation and pose estimation.

- track.py: the generator over frames (prediction, the vote between automatic starts, cancelling);
- initialise.py: the first frame without a start pose (placement, headings, leg grid, refinement);
- frame.py: one frame, the paper's Fig. 11 loop (segmentation -> ICP and pose -> draping and wind -> repeat);
- fit.py: the ICP rounds and pose solves, the skirt's correspondence weights, the sampling of start poses;
- priors.py: the temporal and neutral pulls of the pose solve; wind_search.py, pelvis_tilt.py: the searches
  with the pose fixed; leg_mirror.py: a hidden thigh mirrored front / back as one more start;
- model.py, skirt_model.py: what is posed and projected (body, draped skirt); settings.py: every setting;
  result.py, timing.py: what a frame returns and its seconds per stage; metrics.py: accuracy against a truth.
"""
