"""Camera-based deck rotation estimation (seed Ch. 5): pinhole camera, rendering, detection, estimators."""
