// Cart geometry from a module's YAML params (shared by ms-visual-servo and ms-o2a).
#pragma once

#include <cmath>

#include "cart_model.h"
#include "ms/params.h"

namespace ms::cart {

/// Reads Dx, a, b, camera_height (all optional); Dx must be non-zero (det J_red = Dx).
inline void loadGeometry(const ms::Params& P, Geometry* g) {
  g->Dx = P.get<double>("Dx", g->Dx);
  g->a = P.get<double>("a", g->a);
  g->b = P.get<double>("b", g->b);
  g->camera_height = P.get<double>("camera_height", g->camera_height);
  if (std::abs(g->Dx) < 1e-6) P.fail("Dx", "must be non-zero (det J_red = Dx)");
}

}  // namespace ms::cart
