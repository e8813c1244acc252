#include "core/field/connection.h"

namespace mf {

Connection euclideanConnection(const Geometry& geometry) {
  Connection c;
  c.toBasis.assign(geometry.area.size(), Mat2::Identity());
  c.angle = geometry.thetaBar;
  return c;
}

}  // namespace mf
