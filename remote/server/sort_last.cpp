#include "remote/server/sort_last.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "protocol/message_codec.hpp"
#include "protocol/stream_decoder.hpp"

namespace hrr::remote {

using namespace protocol;

std::vector<int> assign_meshes(const std::vector<TriangleMesh>& meshes, int ranks) {
    std::vector<std::size_t> order(meshes.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return meshes[a].triangles.size() > meshes[b].triangles.size(); });
    std::vector<std::size_t> load(std::size_t(std::max(1, ranks)), 0);
    std::vector<int> owner(meshes.size(), 0);
    for (std::size_t i : order) {
        const auto lightest = std::size_t(std::min_element(load.begin(), load.end()) - load.begin());
        owner[i] = int(lightest);
        load[lightest] += meshes[i].triangles.size();
    }
    return owner;
}

SceneInfo scene_info_of(const SceneSource& scene) {
    SceneInfo info;
    const Bounds3 b = bounds_of(scene.meshes);
    info.center = {(b.lo[0] + b.hi[0]) / 2, (b.lo[1] + b.hi[1]) / 2, (b.lo[2] + b.hi[2]) / 2};
    info.radius = b.empty() ? 0.0
                            : 0.5 * std::sqrt(std::pow(b.hi[0] - b.lo[0], 2) + std::pow(b.hi[1] - b.lo[1], 2) + std::pow(b.hi[2] - b.lo[2], 2));
    info.timestep_count = scene.timestep_count;
    for (const auto& m : scene.meshes)
        if (std::none_of(info.variants.begin(), info.variants.end(), [&](const auto& v) { return v.first == m.name; }))
            info.variants.emplace_back(m.name, true);
    info.parameters = scene_parameters();
    return info;
}

void composite_nearer(ImageView<Rgba8> color, ImageView<float> depth, ImageView<const Rgba8> other_color,
                      ImageView<const float> other_depth, DepthConvention c) {
    const bool standard = c == DepthConvention::standard;
    for (int y = 0; y < depth.height; ++y) {
        float* d = depth.row(y);
        Rgba8* rgba = color.row(y);
        const float* od = other_depth.row(y);
        const Rgba8* orgba = other_color.row(y);
        for (int x = 0; x < depth.width; ++x)
            if (standard ? od[x] < d[x] : od[x] > d[x]) {
                d[x] = od[x];
                rgba[x] = orgba[x];
            }
    }
}

namespace {

constexpr int tag_status = 2, tag_color = 3, tag_depth = 4;
constexpr int rendered = 0, failed = 1;

void broadcast(MPI_Comm comm, std::vector<std::uint8_t>& bytes) {
    unsigned long long size = bytes.size();
    MPI_Bcast(&size, 1, MPI_UNSIGNED_LONG_LONG, 0, comm);
    bytes.resize(size);
    MPI_Bcast(bytes.data(), int(size), MPI_BYTE, 0, comm);
}

void append(std::vector<std::uint8_t>& out, const Message& m, std::uint32_t& sequence) {
    if (auto error = encode_message(m, sequence++, out)) throw std::runtime_error("sort-last job: " + error->text);
}

}  // namespace

SortLastRenderer::SortLastRenderer(MPI_Comm comm, std::unique_ptr<SceneRenderer> local, SceneInfo whole_scene)
    : comm_(comm), local_(std::move(local)), whole_(std::move(whole_scene)) {
    MPI_Comm_size(comm_, &ranks_);
}

SortLastRenderer::~SortLastRenderer() {
    std::vector<std::uint8_t> stop;
    std::uint32_t sequence = 0;
    append(stop, Bye{0}, sequence);
    broadcast(comm_, stop);
}

bool SortLastRenderer::set_variant_visible(const std::string& name, bool visible) {
    bool known = false;
    for (auto& [n, v] : whole_.variants)
        if (n == name) {
            known = true;
            if (v != visible) ++whole_.modification_count;
            v = visible;
        }
    if (!known) return false;
    local_->set_variant_visible(name, visible);  // false where rank 0 does not own it: fine
    pending_variants_.emplace_back(name, visible);
    return true;
}

void SortLastRenderer::set_parameter(std::uint16_t parameter_id, const protocol::ParameterValue& value) {
    if (parameter_id >= whole_.parameters.size()) throw std::out_of_range("no parameter " + std::to_string(parameter_id));
    auto& info = whole_.parameters[parameter_id];
    if (info.value == value) return;
    info.value = value;
    ++whole_.modification_count;
    local_->set_parameter(parameter_id, value);
    pending_parameters_.push_back(Parameter{parameter_id, value});
}

SceneInfo SortLastRenderer::scene_info() const { return whole_; }

void SortLastRenderer::render(const ViewSpec& view, std::int32_t timestep, const std::vector<Light>& lights,
                              const std::array<float, 4>& background, ImageView<Rgba8> color, ImageView<float> depth) {
    // The job, in HRR/1's own encoding: variant switches, lights, one view.
    std::vector<std::uint8_t> job;
    std::uint32_t sequence = 0;
    for (const auto& [name, visible] : pending_variants_) append(job, Variant{name, visible}, sequence);
    pending_variants_.clear();
    for (const Parameter& p : pending_parameters_) append(job, p, sequence);
    pending_parameters_.clear();
    append(job, Lights{lights}, sequence);
    append(job, ViewRequest{0, 0, timestep, {view}}, sequence);
    broadcast(comm_, job);

    // Every rank answers every job, with a status first: a rank that failed
    // sends no image, and rank 0 never waits for one that will not come.
    std::string failure;
    try {
        local_->render(view, timestep, lights, background, color, depth);
    } catch (const std::exception& e) {
        failure = std::string("rank 0: ") + e.what();
    }
    const auto start = std::chrono::steady_clock::now();
    Image<Rgba8> their_color(view.width, view.height);
    Image<float> their_depth(view.width, view.height);
    const int pixels = int(view.width) * int(view.height);
    for (int r = 1; r < ranks_; ++r) {
        int status = failed;
        MPI_Recv(&status, 1, MPI_INT, r, tag_status, comm_, MPI_STATUS_IGNORE);
        if (status != rendered) {
            if (failure.empty()) failure = "rank " + std::to_string(r) + " could not render (its log says why)";
            continue;
        }
        MPI_Recv(their_color.data(), pixels * 4, MPI_BYTE, r, tag_color, comm_, MPI_STATUS_IGNORE);
        MPI_Recv(their_depth.data(), pixels, MPI_FLOAT, r, tag_depth, comm_, MPI_STATUS_IGNORE);
        if (failure.empty()) composite_nearer(color, depth, their_color.view(), their_depth.view(), view.depth_convention);
    }
    composite_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (!failure.empty()) throw std::runtime_error("sort-last: " + failure);
}

namespace {

// One job of rank 0's: its view, after applying the variant switches and lights it carries; nullopt for "stop".
std::optional<ViewRequest> read_job(const std::vector<std::uint8_t>& job, Renderer& local, std::vector<Light>& lights) {
    StreamDecoder decoder;
    std::span<const std::uint8_t> input(job);
    std::optional<ViewRequest> request;
    while (!input.empty()) {
        auto step = decoder.decode(input);
        if (auto* error = std::get_if<ProtocolError>(&step)) throw std::runtime_error("sort-last job: " + error->text);
        auto* message = std::get_if<Message>(&step);
        if (!message) continue;
        if (std::holds_alternative<Bye>(*message)) return std::nullopt;
        if (auto* v = std::get_if<Variant>(message)) local.set_variant_visible(v->name, v->visible);
        if (auto* p = std::get_if<Parameter>(message)) local.set_parameter(p->parameter_id, p->value);
        if (auto* l = std::get_if<Lights>(message)) lights = l->lights;
        if (auto* r = std::get_if<ViewRequest>(message)) request = *r;
    }
    if (!request) throw std::runtime_error("sort-last job without a view");
    return request;
}

}  // namespace

void run_sort_last_worker(MPI_Comm comm, Renderer& local) {
    Image<Rgba8> color;
    Image<float> depth;
    std::vector<Light> lights;
    while (true) {
        std::vector<std::uint8_t> job;
        broadcast(comm, job);
        int status = rendered;
        int pixels = 0;
        try {
            const auto request = read_job(job, local, lights);
            if (!request) return;
            const ViewSpec& view = request->views.front();
            if (color.width() != view.width || color.height() != view.height) {
                color = Image<Rgba8>(view.width, view.height);
                depth = Image<float>(view.width, view.height);
            }
            local.render(view, request->timestep, lights, {0, 0, 0, 1}, color.view(), depth.view());
            pixels = int(view.width) * int(view.height);
        } catch (const std::exception& e) {
            spdlog::error("sort-last: this rank cannot render the job: {}", e.what());
            status = failed;
        }
        MPI_Send(&status, 1, MPI_INT, 0, tag_status, comm);
        if (status != rendered) continue;
        MPI_Send(color.data(), pixels * 4, MPI_BYTE, 0, tag_color, comm);
        MPI_Send(depth.data(), pixels, MPI_FLOAT, 0, tag_depth, comm);
    }
}

}  // namespace hrr::remote
