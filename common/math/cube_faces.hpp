#pragma once
// The six 90° faces of a cube map centred at the eyes' midpoint (CONFIG.md
// §2; 000_… §3.5), in the order and orientation the layouts use: front (look
// −z, up +y), back (+z, +y), left (−x, +y), right (+x, +y), top (+y, up +z),
// bottom (−y, up −z). A face's view_id is its index in this order.

#include <array>

#include "common/math/off_axis.hpp"

namespace hrr::math {

enum class CubeFace { front = 0, back = 1, left = 2, right = 3, top = 4, bottom = 5 };
constexpr std::array<CubeFace, 6> all_cube_faces{CubeFace::front, CubeFace::back, CubeFace::left,
                                                 CubeFace::right, CubeFace::top,  CubeFace::bottom};
const char* to_string(CubeFace face);

struct FaceAxes {
    Vec3 look, up;
};
FaceAxes face_axes(CubeFace face);

// A square 90° frustum looking along the face's axis from `centre`.
ViewMatrices cube_face_view(CubeFace face, const Vec3& centre, double near, double far);

}  // namespace hrr::math
