# AprilTag (tag36h11) detection with Debian's python3-apriltag, and the pose from corners.
threads: 1                    # [-] detector threads (2 cores: one per camera)
max_hamming: 1                # [bits] bit errors the detector may correct
decimate: 2.0                 # [-] quad detection on a half-size image (5x faster on noisy frames)
blur_px: 0.0                  # [px] Gaussian blur sigma before quad detection (0.8 for noisy images)
refine_edges: true            # [bool] snap quad edges to gradients
min_white_black_diff: 50      # [grey levels] quad threshold's contrast floor: tiles with less
                              #  are not segmented (library default 5; 50 skips 3-grey-level
                              #  sensor noise, ~3x faster on noisy frames; a tag needs more
                              #  contrast than this to be found: docs/RESULTS.md, perception)
accept_hamming: 0             # [bits] detections with more corrected bits are rejected
min_decision_margin: 25.0     # [-] detections with a weaker decoding margin are rejected
max_reprojection_px: 3.0      # [px] corner reprojection error above this: implausible pose
min_range_m: 0.15             # [m] closer than this: implausible
max_range_m: 40.0             # [m] farther than this: implausible
max_view_angle_rad: 1.50      # [rad] tag normal to line of sight beyond this (86 deg): implausible
# Region of interest (perception/roi.py): search a crop around the tag the estimate predicts.
roi: true                     # [bool] use the prediction when there is one (false: always the full frame)
roi_sigma: 3.0                # [-] standard deviations of the predicted pixel position the crop holds
roi_margin_px: 16.0           # [px] added around the tag's predicted circle
roi_max_sigma_m: 0.5          # [m] a prediction more uncertain than this: full frame
roi_min_tag_px: 16.0          # [px] smallest tag side in the decimated crop (sets the decimation)
roi_min_short_side_px: 10.0   # [px] and its foreshortened side at the predicted viewing angle
roi_max_decimate: 4           # [-] coarsest decimation for a near tag
roi_max_area_fraction: 0.6    # [-] a crop larger than this share of the image: the whole image
roi_max_prediction_age_s: 0.05 # [s] the ROS detector ignores an EKF prediction older than this
