#include "host/scene/transfer_function.h"

namespace bc {

TransferFunction::TransferFunction(std::vector<TfPoint> points) : points_(std::move(points)) {}

}  // namespace bc
