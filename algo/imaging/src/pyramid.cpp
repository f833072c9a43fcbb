// The pyramid classes are templates (their capacity is a compile-time
// parameter). Instantiating one here compiles the header under the flight
// rules' warning set, which test code does not use.
#include "aarvis/imaging/pyramid.hpp"

namespace aarvis::imaging {
template class PyramidF<64, 64, 3>;
template class MaskPyramidU8<64, 64, 3>;
}  // namespace aarvis::imaging
