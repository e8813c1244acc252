// SeamlessMap: the integer-grid map that quad extraction reads (paper Sec. 5.1; Bommes et al. 2009,
// 2013). Per face corner a uv coordinate; across every interior edge a transition function
//     uv_f1(p) = Rot(r_e · 90°) · uv_f0(p) + t_e      for every point p of edge e,
// with f0 = face(halfedge(e,0)), f1 = face(halfedge(e,1)) (geometry.h's convention). r_e = 0, t_e = 0 on
// edges the cut graph does not cross. For an integer-grid map every t_e is integer and every
// singular vertex sits on an integer point, so integer iso-lines match across edges.
#pragma once
#include <array>
#include <vector>

#include "core/common/types.h"

namespace mf {

struct SeamlessMap {
  FaceData<std::array<Vec2, 3>> uv;   // per corner, in fv order starting at from_vertex(fh(t))
  EdgeData<int> rotation;             // r_e in {0,1,2,3}
  EdgeData<Vec2> translation;         // t_e
  EdgeData<bool> cut;                 // edges the cut graph runs along (seams)
  std::vector<int> flippedFaces;      // faces whose map has det J <= 0 (fold-overs), reported
};

// Rotation by r quarter turns, exactly (no trigonometry).
inline Vec2 rotateQuarter(const Vec2& v, int r) {
  switch (((r % 4) + 4) % 4) {
    case 0: return v;
    case 1: return Vec2(-v.y(), v.x());
    case 2: return Vec2(-v.x(), -v.y());
    default: return Vec2(v.y(), -v.x());
  }
}

// A point (uv) or a direction of edge e, given in the chart of the face on its side 0 (fromSide0: the
// face of halfedge(e, 0), f0 above) or side 1, in the other face's chart: the transition or its
// inverse, exactly.
inline Vec2 pointAcrossEdge(const SeamlessMap& map, int e, bool fromSide0, const Vec2& p) {
  const int r = map.rotation[e];
  const Vec2& t = map.translation[e];
  return fromSide0 ? Vec2(rotateQuarter(p, r) + t) : rotateQuarter(p - t, -r);
}
inline Vec2 directionAcrossEdge(const SeamlessMap& map, int e, bool fromSide0, const Vec2& d) {
  return rotateQuarter(d, fromSide0 ? map.rotation[e] : -map.rotation[e]);
}

// The matrix of rotateQuarter(·, r): entries 0 and ±1, exact.
inline Mat2 quarterTurnMatrix(int r) {
  Mat2 m;
  m.col(0) = rotateQuarter(Vec2(1, 0), r);
  m.col(1) = rotateQuarter(Vec2(0, 1), r);
  return m;
}

}  // namespace mf
