"""The silhouette tracker (paper §2 and §4): per frame, alternate segmentation and pose estimation."""
