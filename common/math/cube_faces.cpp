#include "common/math/cube_faces.hpp"

#include "common/math/camera.hpp"

namespace hrr::math {

const char* to_string(CubeFace face) {
    static constexpr const char* names[] = {"front", "back", "left", "right", "top", "bottom"};
    return names[static_cast<int>(face)];
}

FaceAxes face_axes(CubeFace face) {
    switch (face) {
        case CubeFace::front: return {{0, 0, -1}, {0, 1, 0}};
        case CubeFace::back: return {{0, 0, 1}, {0, 1, 0}};
        case CubeFace::left: return {{-1, 0, 0}, {0, 1, 0}};
        case CubeFace::right: return {{1, 0, 0}, {0, 1, 0}};
        case CubeFace::top: return {{0, 1, 0}, {0, 0, 1}};
        case CubeFace::bottom: return {{0, -1, 0}, {0, 0, -1}};
    }
    return {{0, 0, -1}, {0, 1, 0}};
}

ViewMatrices cube_face_view(CubeFace face, const Vec3& centre, double near, double far) {
    const FaceAxes axes = face_axes(face);
    return {look_at(centre, centre + axes.look, axes.up), frustum(-near, near, -near, near, near, far)};
}

}  // namespace hrr::math
