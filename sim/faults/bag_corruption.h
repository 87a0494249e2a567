#pragma once
// The corrupt_message fault on a written bag: appends to a closed ROS1 bag one message whose
// payload is the first half of a real message of the same topic (the one nearest in time), with
// that topic's type, md5sum and definition, at a given record time. A reader sees a message of
// a known type that fails to decode (a counted skip in BagReader). Errors name the bag and topic.

#include <cstdint>
#include <string>

#include "estimator/core/status.h"

namespace omnilivo {

/// Appends the truncated copy at record time t_ns (>= 1) of the message on `topic` nearest to it.
Status appendTruncatedMessage(const std::string& bag_path, const std::string& topic, int64_t t_ns);

}  // namespace omnilivo
