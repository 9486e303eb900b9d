#include "lifelong_mapping/evaluation/map_agreement.h"

namespace lifelong_mapping {
namespace evaluation {
namespace {

int Index(grid::CellState state) {
  return state == grid::CellState::kUnknown ? 0 : (state == grid::CellState::kFree ? 1 : 2);
}

}  // namespace

MapAgreement CompareWithReference(const std::vector<local_maps::PlacedLocalMap>& maps,
                                  const grid::OccupancyGrid& reference, const grid::RayCastOptions& options) {
  const local_maps::RenderedGrid rendered = local_maps::RenderInto(
      maps, reference.origin(), reference.resolution(), cv::Size(reference.width(), reference.height()));
  MapAgreement out;
  for (int r = 0; r < reference.height(); ++r) {
    for (int c = 0; c < reference.width(); ++c) {
      const int a = Index(reference.State(c, r, options)), b = Index(rendered.State(c, r));
      ++out.counts[a][b];
    }
  }
  out.cells = static_cast<size_t>(reference.width()) * reference.height();
  out.known = out.cells - out.counts[0][0];
  out.agree_known = out.counts[1][1] + out.counts[2][2];
  return out;
}

}  // namespace evaluation
}  // namespace lifelong_mapping
