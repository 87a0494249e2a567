#pragma once
// RapidCheck generators of drawn scenarios. Built from independent components (rc::gen::build),
// each shrinking towards its simple value (drawn_spec.h), so a failing case shrinks towards one
// camera, slow walking, no schedules, the default noise and the shortest duration. The draw is
// at full size whatever RapidCheck's size of the case is: every case covers the whole range.

#include <rapidcheck.h>

#include "tests/drawn/drawn_case.h"
#include "tests/drawn/drawn_spec.h"

namespace omnilivo::drawn {

rc::Gen<DrawnSpec> genDrawnSpec(const DrawnParams& params = {});

/// genDrawnSpec mapped through makeDrawnCase.
rc::Gen<DrawnCase> genDrawnCase(const DrawnParams& params = {});

}  // namespace omnilivo::drawn
