#pragma once
// Reprojection of a 2.5D view into another projection (000_… §3.4): every
// source pixel with its depth is taken back to the scene through the inverse
// of the source's projection·view·model and forward through the target's, as
// one 4×4 matrix in double precision, then depth-tested into the target. The
// background never moves and never smears: pixels at the far depth are not
// points. `point` draws one pixel a point; `adaptive` sizes each point by its
// reprojected right, lower and lower right neighbours on the same surface: it
// covers the box of pixels between it and them, up to 3 each way, so a surface
// that comes nearer stays closed however the target is turned, at about a
// pixel a point where the surface barely moved. `mesh` joins each 2×2 block of
// source pixels into two triangles, rasterised with depth and colour
// interpolated and depth-tested: closed at any magnification, and stretched
// across depth edges (a rubber sheet over what the source did not see).
// `mesh_holes` leaves out the triangles whose corners' distances from the eye
// differ by more than mesh_edge_ratio: what the source did not see stays a
// hole. A triangle never has a background corner, so neither smears onto the
// background; a pixel none of whose triangles is drawn is drawn as a point, so
// parts one pixel thin still show. Pixel kernels only, on the pool, each thread drawing its own band of
// target rows, so no two threads write a pixel.

#include <atomic>
#include <optional>
#include <string_view>

#include "common/concurrency/thread_pool.hpp"
#include "common/image/image.hpp"
#include "displaynode/store/frame_store.hpp"

namespace hrr::displaynode {

enum class Splat { point, adaptive, mesh, mesh_holes };

// mesh_holes: a triangle whose corners' distances from the target's eye differ by more than this
// fraction spans a depth edge. A surface seen at 80° from its normal changes by about 0.4 % a pixel
// of a 1600-pixel, 60° view, so only edges are cut.
constexpr double mesh_edge_ratio = 0.05;

// CONFIG.md's names of the methods that move pixels (`points`, `adaptive`, `mesh`, `mesh-holes`).
std::optional<Splat> splat_named(std::string_view name);

// Where points go: colour and window depth of the target's size, in the target's depth convention
// and range (its spec), cleared with clear_target() before the first view of a frame is drawn.
struct ReprojectionTarget {
    ImageView<Rgba8> color;
    ImageView<float> depth;
    protocol::ViewSpec spec;  // projection, view, model; width and height as color's
};

// With a pool, its rows are cleared in parallel (a 1600² target is 20 MB).
void clear_target(ReprojectionTarget& target, Rgba8 background, ThreadPool* pool = nullptr);

struct ReprojectionStats {
    std::size_t points = 0;          // source pixels with a surface
    std::size_t drawn = 0;           // of those, landed inside the target
    std::size_t pixels_written = 0;  // points and adaptive: the pixels the drawn points' splats cover, summed (0 for meshes)
};

// Keeps its buffers from one reprojection to the next (a frame's worth of points), so a display node
// allocates nothing per tick. One call at a time.
class Reprojector {
public:
    explicit Reprojector(ThreadPool& pool) : pool_(pool) {}
    // False (nothing drawn) when the source's or the target's matrices are singular or not finite, or the
    // target is larger than protocol::max_view_extent.
    // With clear_first, the target is cleared to it (as clear_target does) before anything is drawn, whether
    // anything is: `point` and `adaptive` clear each row as their points first reach it, a pass over the
    // target's memory less (20 MB a 1600² eye).
    bool reproject(const DecodedView& source, ReprojectionTarget& target, Splat splat, ReprojectionStats* stats = nullptr,
                   std::optional<Rgba8> clear_first = std::nullopt);

private:
    // Projected source pixels, as arrays (the vectoriser's layout): target pixel coordinates, the pixel they
    // fall in, window depth, clip w (meshes), and what each is: 0 no point; 1 a point in the target; 2 outside
    // it, but a mesh corner. Where kind is 0, x and y are 0; where it is not 1, the pixel is (0, 0). A row for
    // points, every pixel of the source for meshes.
    struct Points {
        std::vector<float> x, y, depth;
        std::vector<float> w;                   // meshes only
        std::vector<std::int16_t> column, row;  // points only; max_view_extent fits
        std::vector<std::uint16_t> kind;
        void resize(std::size_t n, bool mesh);
    };
    static_assert(protocol::max_view_extent <= 32767, "a pixel's column and row fit 16 bits");
    // A point as the splat draws it: its first pixel, its extent (1 to 3 pixels right and down), depth and colour.
    struct PointSplat {
        std::uint16_t column : 14, width : 2;
        std::uint16_t row : 14, height : 2;
        float depth;
        Rgba8 color;
    };
    static_assert(protocol::max_view_extent <= 1u << 14, "a column and a row fit PointSplat");
    class Projection;
    struct Counts {
        std::size_t surface = 0, landed = 0, written = 0;
    };
    Counts draw_points(const DecodedView& source, const Projection& projection, ReprojectionTarget& target, Splat splat, std::size_t bands,
                       const Rgba8* clear_to);
    template <bool adaptive>
    static void extents(const Points& here, const Points* below, int sw, std::uint16_t* out);
    template <bool standard, bool adaptive>
    Counts draw_part(std::size_t part, std::size_t bands, const DecodedView& source, const Projection& projection, ImageView<float> depths,
                     ImageView<Rgba8> colors, const Rgba8* clear_to);
    void draw_mesh(const DecodedView& source, ReprojectionTarget& target, bool holes, std::size_t chunks, std::size_t bands);
    ThreadPool& pool_;
    // Meshes: every source pixel's point, and which of its block's triangles are drawn.
    Points points_;
    std::vector<std::uint8_t> sizes_;
    // The drawing runs a band of target rows a thread, so no two threads write a pixel. Points: per part of
    // the source rows, per band, the splats that wait for that band's owner. Meshes: per chunk of source
    // rows, per band, the blocks that touch that band, by their top-left point.
    std::vector<std::vector<std::vector<PointSplat>>> deferred_;
    std::vector<std::vector<std::vector<std::uint32_t>>> buckets_;
    std::vector<std::uint16_t> band_of_row_;  // of the target's rows
    struct PartRows {
        Points here, below;                 // the row being drawn and the one below it
        std::vector<std::uint16_t> extents;  // the row's splats: width | height << 2, 0 where no point
    };
    std::vector<PartRows> rows_;                // points: per part
    std::vector<Counts> part_counts_;           // points: per part
    std::vector<std::vector<double>> scratch_;  // per task, a row's window positions before they are judged
};

// Of the target's pixels, the share no point reached although points landed on both sides of it in
// its row: the holes reprojection opened (the seeds' hole fraction), not the background.
double hole_fraction(ImageView<const float> depth, protocol::DepthConvention convention);

}  // namespace hrr::displaynode
