#include "estimator/core/status.h"

#include <sstream>

namespace omnilivo {

Error configFieldError(const std::string& what, const std::string& field, const std::string& rule,
                       double value) {
  std::ostringstream os;
  os << what << ": " << field << " must be " << rule << ", got " << value;
  return Error{os.str()};
}

}  // namespace omnilivo
