#include "smurf/core/hit_list.h"

#include <string>

#include "smurf/core/error.h"

namespace smurf {

const Hit& HitList::at(std::size_t i) const {
  if (i >= hits_.size()) {
    throw InvalidArgument("HitList index " + std::to_string(i) + " out of range: the list has " +
                          std::to_string(hits_.size()) + " hits");
  }
  return hits_[i];
}

}  // namespace smurf
