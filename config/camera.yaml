# Cameras: the drone's downward camera and the platform's upward camera (D435i-like, 640x480).
drone:
  width_px: 640                 # [px] image width
  height_px: 480                # [px] image height
  fx_px: 615.0                  # [px] focal length x
  fy_px: 615.0                  # [px] focal length y
  cx_px: 320.0                  # [px] principal point x
  cy_px: 240.0                  # [px] principal point y
  rate_hz: 30.0                 # [Hz] frame rate
  noise_std: 3.0                # [grey levels] additive Gaussian pixel noise (fast mode)
  exposure_s: 0.008             # [s] exposure time: motion blur length (fast mode)
  near_m: 0.05                  # [m] near clipping distance
  far_m: 60.0                   # [m] far clipping distance
platform:
  width_px: 640                 # [px] image width
  height_px: 480                # [px] image height
  fx_px: 615.0                  # [px] focal length x
  fy_px: 615.0                  # [px] focal length y
  cx_px: 320.0                  # [px] principal point x
  cy_px: 240.0                  # [px] principal point y
  rate_hz: 30.0                 # [Hz] frame rate
  noise_std: 3.0                # [grey levels] additive Gaussian pixel noise (fast mode)
  exposure_s: 0.008             # [s] exposure time: motion blur length (fast mode)
  near_m: 0.05                  # [m] near clipping distance
  far_m: 60.0                   # [m] far clipping distance
drone_camera_tilt_rad: 1.25     # [rad] drone camera tilted forward from straight down (72 deg: the
                                #  sprint-then-brake glide is shallow; docs/RESULTS.md, camera mount)
drone_tag_id: 1                 # [-] tag36h11 id under the drone, seen by the upward camera
drone_tag_size_m: 0.16          # [m] black-square edge of the drone's tag
