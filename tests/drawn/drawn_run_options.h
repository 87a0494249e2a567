#pragma once
// How a drawn scenario is simulated and estimated besides the Scenario itself: the estimator
// preset and vision switch (`omnilivo run --config ... --vision ...`) and the images' read noise
// (`omnilivo simulate --image-noise ...`). Everything here changes the result, so a failing
// case prints it as the command line that reproduces it (drawn_case.h).

#include <string>

namespace omnilivo::drawn {

struct DrawnRunOptions {
  std::string preset = "estimator/config/livo_sim.yaml";  // relative to the source tree
  bool vision = true;
  double image_noise_sigma_dn = 1.0;  // SequenceOptions::image_noise_sigma_dn
  // The one exception: an observer that changes no result, so no command line repeats it. Keeps
  // every frame's reference choices (VisionConfig::record_tracks, VisionFrameStats::tracks).
  bool record_tracks = false;
};

/// The preset's path: as given when absolute, else under the source tree.
std::string presetPath(const DrawnRunOptions& options);

}  // namespace omnilivo::drawn
