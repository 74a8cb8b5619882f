// The OpenCL backend: the shared path code of kernels/path.h as an OpenCL C
// 1.2 kernel (kernels/trace.cl), one work-item a path, its ray queries
// answered by a flat binary BVH (kernels/bvh.h) that Embree's builder makes
// on the host. Every OpenCL call is checked and a failure becomes a
// RuntimeFailure naming the call and the error code.
//
// PoCL (../../shared/DEPS.md pitfall 4): one fixed local size, the global size
// rounded up to a multiple of it (the kernel returns at once past the pass),
// no cross-work-item waits; the first launch compiles the kernel (1-3 s,
// cached under POCL_CACHE_DIR).
#include <CL/cl.h>
#include <embree3/rtcore.h>
#include <embree3/rtcore_builder.h>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <new>
#include <numeric>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "backend.h"
#include "embedded/microscatter_bsdf.h"
#include "kernels/bvh.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/core/strings.h"
#include "wave_internal.h"

namespace microscatter::bsdf::detail {
namespace {

// Work-items per work-group: fixed, so PoCL compiles the kernel once.
constexpr std::size_t kLocalSize = 64;
// Default OpenCL C arithmetic. Measured on PoCL 3.1 (HEMISPHERES, 0.5 M
// triangles): -cl-mad-enable changed neither speed nor outcomes;
// -cl-fast-relaxed-math was 20% faster only until bvh.h stopped using fmin/
// fmax, and moved a few more outcomes away from the Embree backend's.
constexpr const char* kBuildOptions = "-cl-std=CL1.2";

const char* ClErrorName(cl_int code) {
    switch (code) {
        case CL_DEVICE_NOT_FOUND:
            return "CL_DEVICE_NOT_FOUND";
        case CL_DEVICE_NOT_AVAILABLE:
            return "CL_DEVICE_NOT_AVAILABLE";
        case CL_COMPILER_NOT_AVAILABLE:
            return "CL_COMPILER_NOT_AVAILABLE";
        case CL_MEM_OBJECT_ALLOCATION_FAILURE:
            return "CL_MEM_OBJECT_ALLOCATION_FAILURE";
        case CL_OUT_OF_RESOURCES:
            return "CL_OUT_OF_RESOURCES";
        case CL_OUT_OF_HOST_MEMORY:
            return "CL_OUT_OF_HOST_MEMORY";
        case CL_BUILD_PROGRAM_FAILURE:
            return "CL_BUILD_PROGRAM_FAILURE";
        case CL_INVALID_VALUE:
            return "CL_INVALID_VALUE";
        case CL_INVALID_PLATFORM:
            return "CL_INVALID_PLATFORM";
        case CL_INVALID_DEVICE:
            return "CL_INVALID_DEVICE";
        case CL_INVALID_CONTEXT:
            return "CL_INVALID_CONTEXT";
        case CL_INVALID_COMMAND_QUEUE:
            return "CL_INVALID_COMMAND_QUEUE";
        case CL_INVALID_MEM_OBJECT:
            return "CL_INVALID_MEM_OBJECT";
        case CL_INVALID_BUILD_OPTIONS:
            return "CL_INVALID_BUILD_OPTIONS";
        case CL_INVALID_PROGRAM:
            return "CL_INVALID_PROGRAM";
        case CL_INVALID_PROGRAM_EXECUTABLE:
            return "CL_INVALID_PROGRAM_EXECUTABLE";
        case CL_INVALID_KERNEL_NAME:
            return "CL_INVALID_KERNEL_NAME";
        case CL_INVALID_KERNEL:
            return "CL_INVALID_KERNEL";
        case CL_INVALID_ARG_INDEX:
            return "CL_INVALID_ARG_INDEX";
        case CL_INVALID_ARG_VALUE:
            return "CL_INVALID_ARG_VALUE";
        case CL_INVALID_ARG_SIZE:
            return "CL_INVALID_ARG_SIZE";
        case CL_INVALID_KERNEL_ARGS:
            return "CL_INVALID_KERNEL_ARGS";
        case CL_INVALID_WORK_DIMENSION:
            return "CL_INVALID_WORK_DIMENSION";
        case CL_INVALID_WORK_GROUP_SIZE:
            return "CL_INVALID_WORK_GROUP_SIZE";
        case CL_INVALID_GLOBAL_WORK_SIZE:
            return "CL_INVALID_GLOBAL_WORK_SIZE";
        case CL_INVALID_BUFFER_SIZE:
            return "CL_INVALID_BUFFER_SIZE";
        case -1001:
            return "CL_PLATFORM_NOT_FOUND_KHR";
        default:
            return "unknown OpenCL error";
    }
}

void Check(cl_int code, const char* call) {
    if (code != CL_SUCCESS) {
        throw RuntimeFailure(
            fmt::format("OpenCL: {} failed: {} ({})", call, ClErrorName(code), code));
    }
}

// Owns one OpenCL object (context, queue, program, kernel, buffer).
template <typename T, cl_int(CL_API_CALL* Release)(T)>
class ClHandle {
  public:
    ClHandle() = default;
    explicit ClHandle(T handle) : handle_(handle) {}
    ~ClHandle() { reset(); }
    ClHandle(ClHandle&& other) noexcept : handle_(std::exchange(other.handle_, nullptr)) {}
    ClHandle& operator=(ClHandle&& other) noexcept {
        if (this != &other) {
            reset();
            handle_ = std::exchange(other.handle_, nullptr);
        }
        return *this;
    }
    ClHandle(const ClHandle&) = delete;
    ClHandle& operator=(const ClHandle&) = delete;
    T get() const { return handle_; }
    void reset() {
        if (handle_ != nullptr) Release(handle_);
        handle_ = nullptr;
    }

  private:
    T handle_ = nullptr;
};

using Context = ClHandle<cl_context, clReleaseContext>;
using Queue = ClHandle<cl_command_queue, clReleaseCommandQueue>;
using Program = ClHandle<cl_program, clReleaseProgram>;
using Kernel = ClHandle<cl_kernel, clReleaseKernel>;
using Buffer = ClHandle<cl_mem, clReleaseMemObject>;

std::string PlatformString(cl_platform_id platform, cl_platform_info what) {
    std::size_t size = 0;
    Check(clGetPlatformInfo(platform, what, 0, nullptr, &size), "clGetPlatformInfo");
    std::string text(size, '\0');
    Check(clGetPlatformInfo(platform, what, size, text.data(), nullptr), "clGetPlatformInfo");
    while (!text.empty() && text.back() == '\0') text.pop_back();
    return text;
}

std::string DeviceString(cl_device_id device, cl_device_info what) {
    std::size_t size = 0;
    Check(clGetDeviceInfo(device, what, 0, nullptr, &size), "clGetDeviceInfo");
    std::string text(size, '\0');
    Check(clGetDeviceInfo(device, what, size, text.data(), nullptr), "clGetDeviceInfo");
    while (!text.empty() && text.back() == '\0') text.pop_back();
    return text;
}

struct DeviceEntry {
    std::size_t platform_index = 0;
    std::size_t device_index = 0;
    cl_platform_id platform = nullptr;
    cl_device_id device = nullptr;
    std::string platform_name;
    std::string device_name;
    cl_uint compute_units = 0;

    std::string Line() const {
        return fmt::format("{}:{} {}: {}", platform_index, device_index, platform_name,
                           device_name);
    }
};

// Every device of every platform; an empty list when there is no platform
// (the ICD loader then reports CL_PLATFORM_NOT_FOUND_KHR).
std::vector<DeviceEntry> EnumerateDevices() {
    cl_uint platform_count = 0;
    cl_int status = clGetPlatformIDs(0, nullptr, &platform_count);
    if (status == -1001 || platform_count == 0) return {};
    Check(status, "clGetPlatformIDs");
    std::vector<cl_platform_id> platforms(platform_count);
    Check(clGetPlatformIDs(platform_count, platforms.data(), nullptr), "clGetPlatformIDs");
    std::vector<DeviceEntry> entries;
    for (std::size_t p = 0; p < platforms.size(); ++p) {
        cl_uint device_count = 0;
        status = clGetDeviceIDs(platforms[p], CL_DEVICE_TYPE_ALL, 0, nullptr, &device_count);
        if (status == CL_DEVICE_NOT_FOUND || device_count == 0) continue;
        Check(status, "clGetDeviceIDs");
        std::vector<cl_device_id> devices(device_count);
        Check(
            clGetDeviceIDs(platforms[p], CL_DEVICE_TYPE_ALL, device_count, devices.data(), nullptr),
            "clGetDeviceIDs");
        const std::string platform_name = PlatformString(platforms[p], CL_PLATFORM_NAME);
        for (std::size_t d = 0; d < devices.size(); ++d) {
            DeviceEntry entry;
            entry.platform_index = p;
            entry.device_index = d;
            entry.platform = platforms[p];
            entry.device = devices[d];
            entry.platform_name = platform_name;
            entry.device_name = DeviceString(devices[d], CL_DEVICE_NAME);
            Check(clGetDeviceInfo(devices[d], CL_DEVICE_MAX_COMPUTE_UNITS, sizeof(cl_uint),
                                  &entry.compute_units, nullptr),
                  "clGetDeviceInfo(CL_DEVICE_MAX_COMPUTE_UNITS)");
            entries.push_back(std::move(entry));
        }
    }
    return entries;
}

// "" → the first device; "P:D" → by index; else the first device whose
// platform or device name contains `spec`, ignoring case.
const DeviceEntry& SelectDevice(const std::vector<DeviceEntry>& devices, const std::string& spec) {
    auto listing = [&] {
        std::string text;
        for (const DeviceEntry& entry : devices) text += "\n  " + entry.Line();
        return text;
    };
    if (devices.empty()) {
        throw RuntimeFailure("OpenCL: no OpenCL device found (no platform has a device)");
    }
    if (spec.empty()) return devices.front();
    const std::size_t colon = spec.find(':');
    const bool is_index =
        colon != std::string::npos && colon > 0 && colon + 1 < spec.size() &&
        std::all_of(
            spec.begin(), spec.end(),
            [](char c) { return c == ':' || std::isdigit(static_cast<unsigned char>(c)); }) &&
        spec.find(':', colon + 1) == std::string::npos;
    if (is_index) {
        const unsigned long p = std::strtoul(spec.substr(0, colon).c_str(), nullptr, 10);
        const unsigned long d = std::strtoul(spec.substr(colon + 1).c_str(), nullptr, 10);
        for (const DeviceEntry& entry : devices) {
            if (entry.platform_index == p && entry.device_index == d) return entry;
        }
        throw RuntimeFailure(fmt::format(
            "OpenCL: no device {} (platform:device); the devices are:{}", spec, listing()));
    }
    const std::string needle = ToLower(spec);
    for (const DeviceEntry& entry : devices) {
        if (ToLower(entry.platform_name).find(needle) != std::string::npos ||
            ToLower(entry.device_name).find(needle) != std::string::npos) {
            return entry;
        }
    }
    throw RuntimeFailure(
        fmt::format("OpenCL: no device matches \"{}\"; the devices are:{}", spec, listing()));
}

// A kernel program's text: `main_name` (trace.cl or wave.cl) with each line
// `#include "X"` replaced by X's text, X one of `headers`; all embedded at
// build time or read from $MICROSCATTER_KERNEL_DIR (for iterating on the
// kernels without a rebuild). #line directives keep the build log's line
// numbers per file.
std::string KernelSource(const std::string& main_name,
                         const std::vector<std::pair<std::string, std::string_view>>& files) {
    const char* dir = std::getenv("MICROSCATTER_KERNEL_DIR");
    auto text_of = [&](const std::string& name) -> std::string {
        for (const auto& [file, embedded_text] : files) {
            if (file != name) continue;
            if (dir != nullptr && dir[0] != '\0')
                return ReadFileToString(std::string(dir) + "/" + name);
            return std::string(embedded_text);
        }
        throw std::logic_error(fmt::format("OpenCL kernel {} is not embedded", name));
    };
    const std::string main_text = text_of(main_name);
    std::string source;
    std::size_t line_number = 0;
    std::size_t begin = 0;
    while (begin < main_text.size()) {
        std::size_t end = main_text.find('\n', begin);
        if (end == std::string::npos) end = main_text.size();
        const std::string_view line(main_text.data() + begin, end - begin);
        ++line_number;
        if (line.rfind("#include", 0) == 0) {
            std::string included;
            for (const auto& entry : files) {
                if (entry.first != main_name && line == "#include \"" + entry.first + "\"") {
                    included = entry.first;
                }
            }
            if (included.empty()) {
                throw RuntimeFailure(
                    fmt::format("OpenCL kernel {} line {}: only the project's kernel headers "
                                "may be included, not: {}",
                                main_name, line_number, line));
            }
            source += fmt::format("#line 1 \"{}\"\n", included);
            source += text_of(included);
            source += fmt::format("\n#line {} \"{}\"\n", line_number + 1, main_name);
        } else {
            source.append(line);
            source += '\n';
        }
        begin = end + 1;
    }
    return source;
}

std::string TraceKernelSource() {
    return KernelSource("trace.cl", {{"trace.cl", embedded::trace_cl()},
                                     {"bvh.h", embedded::bvh_h()},
                                     {"path.h", embedded::path_h()}});
}

std::string WaveKernelSource() {
    return KernelSource("wave.cl",
                        {{"wave.cl", embedded::wave_cl()}, {"phase.h", embedded::phase_h()}});
}

// The program of `source` built for `device`; RuntimeFailure with the build
// log if it does not build.
Program BuildProgram(cl_context context, cl_device_id device, const std::string& source,
                     const char* name, const std::string& description, const char* options) {
    const char* text = source.c_str();
    const std::size_t length = source.size();
    cl_int status = CL_SUCCESS;
    Program program(clCreateProgramWithSource(context, 1, &text, &length, &status));
    Check(status, "clCreateProgramWithSource");
    status = clBuildProgram(program.get(), 1, &device, options, nullptr, nullptr);
    if (status != CL_SUCCESS) {
        std::string log;
        std::size_t size = 0;
        if (clGetProgramBuildInfo(program.get(), device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &size) ==
            CL_SUCCESS) {
            log.resize(size);
            clGetProgramBuildInfo(program.get(), device, CL_PROGRAM_BUILD_LOG, size, log.data(),
                                  nullptr);
            while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
        }
        throw RuntimeFailure(
            fmt::format("OpenCL: clBuildProgram failed for {} on {}: {} ({}); "
                        "build log:\n{}",
                        name, description, ClErrorName(status), status, log));
    }
    return program;
}

// A read-only buffer holding `bytes` bytes of `data` (at least 16 bytes:
// OpenCL has no empty buffers; none copied when data is null).
Buffer ReadOnlyBuffer(cl_context context, const void* data, std::size_t bytes, const char* call) {
    cl_int status = CL_SUCCESS;
    const bool copy = data != nullptr && bytes > 0;
    Buffer buffer(clCreateBuffer(context, CL_MEM_READ_ONLY | (copy ? CL_MEM_COPY_HOST_PTR : 0),
                                 std::max<std::size_t>(bytes, 16),
                                 copy ? const_cast<void*>(data) : nullptr, &status));
    Check(status, call);
    return buffer;
}

// A device chosen as SelectDevice does, with its context and in-order queue.
struct OpenDevice {
    cl_device_id device = nullptr;
    std::string description;  // "name (platform), N compute units"
    Context context;
    Queue queue;
};

OpenDevice Open(const std::string& spec) {
    const std::vector<DeviceEntry> devices = EnumerateDevices();
    const DeviceEntry& entry = SelectDevice(devices, spec);
    OpenDevice d;
    d.device = entry.device;
    d.description = fmt::format("{} ({}), {} compute units", entry.device_name, entry.platform_name,
                                entry.compute_units);
    cl_int status = CL_SUCCESS;
    const cl_context_properties properties[] = {
        CL_CONTEXT_PLATFORM, reinterpret_cast<cl_context_properties>(entry.platform), 0};
    d.context = Context(clCreateContext(properties, 1, &d.device, nullptr, nullptr, &status));
    Check(status, "clCreateContext");
    d.queue = Queue(clCreateCommandQueue(d.context.get(), d.device, 0, &status));
    Check(status, "clCreateCommandQueue");
    return d;
}

// The largest power of two work-group size up to `wanted` that `kernel` allows on `device`.
std::size_t LocalSize(cl_kernel kernel, cl_device_id device, std::size_t wanted) {
    std::size_t allowed = 0;
    Check(clGetKernelWorkGroupInfo(kernel, device, CL_KERNEL_WORK_GROUP_SIZE, sizeof(allowed),
                                   &allowed, nullptr),
          "clGetKernelWorkGroupInfo(CL_KERNEL_WORK_GROUP_SIZE)");
    std::size_t local = wanted;
    while (local > 1 && local > allowed) local /= 2;
    return local;
}

// --- BVH construction with Embree's builder (rtcBuildBVH) -------------------

// The builder's tree, in memory from its thread-local allocator: both node
// kinds start with `count` (MS_BVH_INNER or the leaf's triangle count).
struct BuildNode {
    std::uint32_t count;
};
struct BuildInner {
    BuildNode head;
    std::uint32_t child_count;
    BuildNode* children[2];
    RTCBounds bounds[2];
};
struct BuildLeaf {
    BuildNode head;
    std::uint32_t prims[MS_BVH_MAX_LEAF];
};

void* CreateInner(RTCThreadLocalAllocator allocator, unsigned int /*child_count*/, void* /*user*/) {
    void* memory = rtcThreadLocalAlloc(allocator, sizeof(BuildInner), alignof(BuildInner));
    auto* node = new (memory) BuildInner{};
    node->head.count = MS_BVH_INNER;
    return node;
}

void SetChildren(void* node_ptr, void** children, unsigned int child_count, void* /*user*/) {
    auto* node = static_cast<BuildInner*>(node_ptr);
    node->child_count = std::min(child_count, 2u);
    for (unsigned int i = 0; i < node->child_count; ++i) {
        node->children[i] = static_cast<BuildNode*>(children[i]);
    }
}

void SetBounds(void* node_ptr, const RTCBounds** bounds, unsigned int child_count, void* /*user*/) {
    auto* node = static_cast<BuildInner*>(node_ptr);
    for (unsigned int i = 0; i < std::min(child_count, 2u); ++i) node->bounds[i] = *bounds[i];
}

void* CreateLeaf(RTCThreadLocalAllocator allocator, const RTCBuildPrimitive* prims,
                 std::size_t prim_count, void* /*user*/) {
    void* memory = rtcThreadLocalAlloc(allocator, sizeof(BuildLeaf), alignof(BuildLeaf));
    auto* leaf = new (memory) BuildLeaf{};
    // The builder keeps leaves within maxLeafSize (MS_BVH_MAX_LEAF); the
    // clamp only guards the array.
    const std::size_t n = std::min<std::size_t>(prim_count, MS_BVH_MAX_LEAF);
    leaf->head.count = static_cast<std::uint32_t>(n);
    for (std::size_t i = 0; i < n; ++i) leaf->prims[i] = prims[i].primID;
    return leaf;
}

void OnEmbreeError(void* user, RTCError code, const char* text) {
    auto* message = static_cast<std::string*>(user);
    if (message->empty()) {
        *message = fmt::format("Embree error {}: {}", static_cast<int>(code),
                               text != nullptr ? text : "(no message)");
    }
}

MsBvhNode MakeNode(const RTCBounds& box) {
    MsBvhNode node;
    node.lower[0] = box.lower_x;
    node.lower[1] = box.lower_y;
    node.lower[2] = box.lower_z;
    node.upper[0] = box.upper_x;
    node.upper[1] = box.upper_y;
    node.upper[2] = box.upper_z;
    node.index = 0;
    node.count = 0;
    return node;
}

// Depth first, left child next: the node at `index` + 1 is an inner node's
// left child and its `index` field holds the right child's.
void Flatten(const BuildNode* node, const RTCBounds& box, const microgeom::Mesh& mesh, int depth,
             FlatBvh& out) {
    out.depth = std::max(out.depth, depth);
    if (node->count == MS_BVH_INNER) {
        const auto* inner = reinterpret_cast<const BuildInner*>(node);
        if (inner->child_count == 1) {  // not made by a binary build; kept safe
            Flatten(inner->children[0], inner->bounds[0], mesh, depth, out);
            return;
        }
        const std::size_t index = out.nodes.size();
        out.nodes.push_back(MakeNode(box));
        out.nodes[index].count = MS_BVH_INNER;
        Flatten(inner->children[0], inner->bounds[0], mesh, depth + 1, out);
        out.nodes[index].index = static_cast<std::uint32_t>(out.nodes.size());
        Flatten(inner->children[1], inner->bounds[1], mesh, depth + 1, out);
        return;
    }
    const auto* leaf = reinterpret_cast<const BuildLeaf*>(node);
    MsBvhNode flat = MakeNode(box);
    flat.index = static_cast<std::uint32_t>(out.triangles.size());
    flat.count = leaf->head.count;
    out.nodes.push_back(flat);
    for (std::uint32_t i = 0; i < leaf->head.count; ++i) {
        const microgeom::Triangle& tri = mesh.triangles[leaf->prims[i]];
        out.triangles.push_back(MsBvhTriangle{{tri[0], tri[1], tri[2]}, leaf->prims[i]});
    }
}

}  // namespace

FlatBvh BuildFlatBvh(const microgeom::Mesh& mesh) {
    microgeom::CheckIndices(mesh);
    FlatBvh out;
    if (mesh.triangles.empty()) {
        out.nodes.push_back(MakeNode(RTCBounds{}));  // an empty leaf
        return out;
    }
    if (mesh.triangles.size() > std::numeric_limits<std::uint32_t>::max() / 2) {
        throw InvalidArgument(
            fmt::format("OpenCL backend: mesh {} has {} triangles, more than "
                        "the BVH's 32-bit indices allow",
                        mesh.source, mesh.triangles.size()));
    }
    std::vector<RTCBuildPrimitive> prims(mesh.triangles.size());
    RTCBounds root;
    root.lower_x = root.lower_y = root.lower_z = std::numeric_limits<float>::infinity();
    root.upper_x = root.upper_y = root.upper_z = -std::numeric_limits<float>::infinity();
    root.align0 = root.align1 = 0.0f;
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        const microgeom::Triangle& tri = mesh.triangles[i];
        RTCBuildPrimitive& prim = prims[i];
        const microgeom::Vec3f& a = mesh.positions[tri[0]];
        const microgeom::Vec3f& b = mesh.positions[tri[1]];
        const microgeom::Vec3f& c = mesh.positions[tri[2]];
        prim.lower_x = std::min({a.x, b.x, c.x});
        prim.lower_y = std::min({a.y, b.y, c.y});
        prim.lower_z = std::min({a.z, b.z, c.z});
        prim.upper_x = std::max({a.x, b.x, c.x});
        prim.upper_y = std::max({a.y, b.y, c.y});
        prim.upper_z = std::max({a.z, b.z, c.z});
        prim.geomID = 0;
        prim.primID = static_cast<unsigned int>(i);
        root.lower_x = std::min(root.lower_x, prim.lower_x);
        root.lower_y = std::min(root.lower_y, prim.lower_y);
        root.lower_z = std::min(root.lower_z, prim.lower_z);
        root.upper_x = std::max(root.upper_x, prim.upper_x);
        root.upper_y = std::max(root.upper_y, prim.upper_y);
        root.upper_z = std::max(root.upper_z, prim.upper_z);
    }

    std::string error;
    RTCDevice device = rtcNewDevice("");
    if (device == nullptr) {
        throw RuntimeFailure(fmt::format("Embree: rtcNewDevice failed (error {})",
                                         static_cast<int>(rtcGetDeviceError(nullptr))));
    }
    rtcSetDeviceErrorFunction(device, OnEmbreeError, &error);
    RTCBVH bvh = rtcNewBVH(device);
    RTCBuildArguments args = rtcDefaultBuildArguments();
    args.buildQuality = RTC_BUILD_QUALITY_MEDIUM;  // binned SAH (HIGH adds spatial splits)
    args.maxBranchingFactor = 2;
    args.maxDepth = MS_BVH_MAX_DEPTH - 1;
    args.sahBlockSize = 1;
    args.minLeafSize = 1;
    args.maxLeafSize = MS_BVH_MAX_LEAF;
    args.traversalCost = 1.0f;
    args.intersectionCost = 1.0f;
    args.bvh = bvh;
    args.primitives = prims.data();
    args.primitiveCount = prims.size();
    args.primitiveArrayCapacity = prims.size();
    args.createNode = CreateInner;
    args.setNodeChildren = SetChildren;
    args.setNodeBounds = SetBounds;
    args.createLeaf = CreateLeaf;
    void* tree = bvh != nullptr ? rtcBuildBVH(&args) : nullptr;
    if (tree != nullptr && error.empty()) {
        Flatten(static_cast<const BuildNode*>(tree), root, mesh, 0, out);
    }
    if (bvh != nullptr) rtcReleaseBVH(bvh);
    rtcReleaseDevice(device);
    if (tree == nullptr || !error.empty()) {
        throw RuntimeFailure(fmt::format("Embree: rtcBuildBVH failed for mesh {}: {}", mesh.source,
                                         error.empty() ? "no tree returned" : error));
    }
    if (out.depth >= MS_BVH_MAX_DEPTH) {
        throw RuntimeFailure(
            fmt::format("OpenCL backend: the BVH of mesh {} is {} levels deep, "
                        "more than the kernel's stack of {}",
                        mesh.source, out.depth, MS_BVH_MAX_DEPTH));
    }
    return out;
}

namespace {

class OpenClBackend final : public TraceBackend {
  public:
    OpenClBackend(const TraceScene& scene, const std::string& device_spec) {
        if (scene.mesh == nullptr) throw InvalidArgument("OpenCL backend: TraceScene.mesh is null");
        const microgeom::Mesh& mesh = *scene.mesh;
        const std::size_t per_triangle = scene.smooth ? 12 : 3;
        if (scene.face_normals.size() != per_triangle * mesh.triangles.size()) {
            throw InvalidArgument(fmt::format(
                "OpenCL backend: TraceScene.face_normals has {} floats, expected {} x {} "
                "triangles",
                scene.face_normals.size(), per_triangle, mesh.triangles.size()));
        }
        cl_ = Open(device_spec);
        BuildKernel();

        const FlatBvh bvh = BuildFlatBvh(mesh);
        nodes_ = MakeBuffer(bvh.nodes.data(), bvh.nodes.size() * sizeof(MsBvhNode));
        triangles_ = MakeBuffer(bvh.triangles.data(), bvh.triangles.size() * sizeof(MsBvhTriangle));
        vertices_ = MakeBuffer(mesh.positions.data(), mesh.positions.size() * sizeof(float) * 3);
        normals_ = MakeBuffer(scene.face_normals.data(), scene.face_normals.size() * sizeof(float));
        fresnel_ = MakeBuffer(nullptr, sizeof(float));
    }

    std::string name() const override { return "opencl"; }
    std::string device() const override { return cl_.description; }

    std::uint64_t TracePass(const MsSliceParams& params, const std::vector<float>& fresnel,
                            MsPathOutcome* outcomes, float* weights) override {
        if (params.grid <= 0 || params.grid > 65535) {
            throw InvalidArgument(fmt::format(
                "OpenCL backend: MsSliceParams.grid = {}, allowed (0, 65535]", params.grid));
        }
        if (params.n_weights < 0 || params.n_weights > MS_MAX_WEIGHTS) {
            throw InvalidArgument(
                fmt::format("OpenCL backend: MsSliceParams.n_weights = {}, allowed [0, {}]",
                            params.n_weights, MS_MAX_WEIGHTS));
        }
        if (params.material == MS_MATERIAL_CONDUCTOR &&
            (params.fresnel_size < 2 ||
             fresnel.size() < static_cast<std::size_t>(params.n_weights) *
                                  static_cast<std::size_t>(params.fresnel_size))) {
            throw InvalidArgument(fmt::format(
                "OpenCL backend: conductor needs a Fresnel table of n_weights x fresnel_size = "
                "{} x {} floats (fresnel_size >= 2), got {}",
                params.n_weights, params.fresnel_size, fresnel.size()));
        }
        std::lock_guard<std::mutex> lock(mutex_);
        const std::size_t count =
            static_cast<std::size_t>(params.grid) * static_cast<std::size_t>(params.grid);
        const std::size_t n_weights = static_cast<std::size_t>(params.n_weights);
        Reserve(count, n_weights);
        if (fresnel != fresnel_host_) UploadFresnel(fresnel);

        const cl_uint count_arg = static_cast<cl_uint>(count);
        cl_kernel k = kernel_.get();
        cl_mem nodes = nodes_.get(), triangles = triangles_.get(), vertices = vertices_.get();
        cl_mem normals = normals_.get(), table = fresnel_.get();
        cl_mem out = outcomes_.get(), out_weights = weights_.get(), out_rays = rays_.get();
        Check(clSetKernelArg(k, 0, sizeof(MsSliceParams), &params), "clSetKernelArg(params)");
        Check(clSetKernelArg(k, 1, sizeof(cl_mem), &nodes), "clSetKernelArg(nodes)");
        Check(clSetKernelArg(k, 2, sizeof(cl_mem), &triangles), "clSetKernelArg(triangles)");
        Check(clSetKernelArg(k, 3, sizeof(cl_mem), &vertices), "clSetKernelArg(vertices)");
        Check(clSetKernelArg(k, 4, sizeof(cl_mem), &normals), "clSetKernelArg(face_normals)");
        Check(clSetKernelArg(k, 5, sizeof(cl_mem), &table), "clSetKernelArg(fresnel)");
        Check(clSetKernelArg(k, 6, sizeof(cl_uint), &count_arg), "clSetKernelArg(count)");
        Check(clSetKernelArg(k, 7, sizeof(cl_mem), &out), "clSetKernelArg(outcomes)");
        Check(clSetKernelArg(k, 8, sizeof(cl_mem), &out_weights), "clSetKernelArg(weights)");
        Check(clSetKernelArg(k, 9, sizeof(cl_mem), &out_rays), "clSetKernelArg(rays)");
        const std::size_t global = (count + local_size_ - 1) / local_size_ * local_size_;
        Check(clEnqueueNDRangeKernel(cl_.queue.get(), k, 1, nullptr, &global, &local_size_, 0,
                                     nullptr, nullptr),
              "clEnqueueNDRangeKernel(trace_pass)");
        Check(clEnqueueReadBuffer(cl_.queue.get(), out, CL_FALSE, 0, count * sizeof(MsPathOutcome),
                                  outcomes, 0, nullptr, nullptr),
              "clEnqueueReadBuffer(outcomes)");
        if (n_weights > 0) {
            Check(clEnqueueReadBuffer(cl_.queue.get(), out_weights, CL_FALSE, 0,
                                      count * n_weights * sizeof(float), weights, 0, nullptr,
                                      nullptr),
                  "clEnqueueReadBuffer(weights)");
        }
        rays_host_.resize(count);
        Check(clEnqueueReadBuffer(cl_.queue.get(), out_rays, CL_FALSE, 0, count * sizeof(cl_uint),
                                  rays_host_.data(), 0, nullptr, nullptr),
              "clEnqueueReadBuffer(rays)");
        Check(clFinish(cl_.queue.get()), "clFinish(trace_pass)");
        return std::accumulate(rays_host_.begin(), rays_host_.end(), std::uint64_t{0});
    }

  private:
    void BuildKernel() {
        program_ = BuildProgram(cl_.context.get(), cl_.device, TraceKernelSource(), "trace.cl",
                                cl_.description, kBuildOptions);
        cl_int status = CL_SUCCESS;
        kernel_ = Kernel(clCreateKernel(program_.get(), "trace_pass", &status));
        Check(status, "clCreateKernel(trace_pass)");
        // The fixed local size, unless the device allows fewer work-items
        // for this kernel (then the largest power of two it allows).
        local_size_ = LocalSize(kernel_.get(), cl_.device, kLocalSize);
    }

    Buffer MakeBuffer(const void* data, std::size_t bytes) {
        return ReadOnlyBuffer(cl_.context.get(), data, bytes, "clCreateBuffer");
    }

    Buffer MakeOutputBuffer(std::size_t bytes) {
        cl_int status = CL_SUCCESS;
        Buffer buffer(clCreateBuffer(cl_.context.get(), CL_MEM_WRITE_ONLY,
                                     std::max<std::size_t>(bytes, 16), nullptr, &status));
        Check(status, "clCreateBuffer(output)");
        return buffer;
    }

    // Output buffers for `count` samples of `n_weights` weights, grown as needed.
    void Reserve(std::size_t count, std::size_t n_weights) {
        if (count > sample_capacity_) {
            outcomes_ = MakeOutputBuffer(count * sizeof(MsPathOutcome));
            rays_ = MakeOutputBuffer(count * sizeof(cl_uint));
            sample_capacity_ = count;
        }
        if (count * n_weights > weight_capacity_ || !weights_.get()) {
            weight_capacity_ = std::max(count * n_weights, weight_capacity_);
            weights_ = MakeOutputBuffer(weight_capacity_ * sizeof(float));
        }
    }

    void UploadFresnel(const std::vector<float>& fresnel) {
        if (fresnel.size() > fresnel_capacity_) {
            fresnel_ = MakeBuffer(nullptr, fresnel.size() * sizeof(float));
            fresnel_capacity_ = fresnel.size();
        }
        if (!fresnel.empty()) {
            Check(clEnqueueWriteBuffer(cl_.queue.get(), fresnel_.get(), CL_TRUE, 0,
                                       fresnel.size() * sizeof(float), fresnel.data(), 0, nullptr,
                                       nullptr),
                  "clEnqueueWriteBuffer(fresnel)");
        }
        fresnel_host_ = fresnel;
    }

    OpenDevice cl_;
    Program program_;
    Kernel kernel_;
    std::size_t local_size_ = kLocalSize;
    Buffer nodes_, triangles_, vertices_, normals_, fresnel_;
    Buffer outcomes_, weights_, rays_;
    std::size_t sample_capacity_ = 0, weight_capacity_ = 0, fresnel_capacity_ = 0;
    std::vector<float> fresnel_host_;
    std::vector<cl_uint> rays_host_;
    std::mutex mutex_;
};

// The facet integral's phasor sums (kernels/wave.cl) on an OpenCL device.
class OpenClWaveKernel final : public WaveKernel {
  public:
    explicit OpenClWaveKernel(const std::string& device_spec) {
        cl_ = Open(device_spec);
        cl_device_fp_config fp64 = 0;
        Check(clGetDeviceInfo(cl_.device, CL_DEVICE_DOUBLE_FP_CONFIG, sizeof(fp64), &fp64, nullptr),
              "clGetDeviceInfo(CL_DEVICE_DOUBLE_FP_CONFIG)");
        if (fp64 == 0) {
            throw RuntimeFailure(fmt::format(
                "OpenCL: {} has no double precision (cl_khr_fp64), which the wave-optics facet "
                "integral needs (phases of 10^3-10^4 rad); use --backend embree or another "
                "--device",
                cl_.description));
        }
        cl_int status = CL_SUCCESS;
        program_ = BuildProgram(cl_.context.get(), cl_.device, WaveKernelSource(), "wave.cl",
                                cl_.description, kBuildOptions);
        kernel_ = Kernel(clCreateKernel(program_.get(), "wave_rows", &status));
        Check(status, "clCreateKernel(wave_rows)");
        local_size_ = LocalSize(kernel_.get(), cl_.device, kLocalSize);
        orders_kernel_ = Kernel(clCreateKernel(program_.get(), "order_sums", &status));
        Check(status, "clCreateKernel(order_sums)");
        orders_local_size_ = LocalSize(orders_kernel_.get(), cl_.device, kLocalSize);
    }

    std::string device() const override { return cl_.description; }

    void Load(const WaveFacets& lit) override {
        const MsWaveParams& p = lit.params;
        if (p.n_sub <= 0 || p.n_lambda <= 0 ||
            lit.facets.size() != static_cast<std::size_t>(p.n_facets) ||
            lit.amplitudes.size() != lit.facets.size() * 2 * static_cast<std::size_t>(p.n_lambda) ||
            lit.k.size() != 3 * static_cast<std::size_t>(p.n_lambda)) {
            throw std::logic_error("OpenCL wave kernel: inconsistent WaveFacets");
        }
        std::lock_guard<std::mutex> lock(mutex_);
        params_ = p;
        facets_ = Upload(lit.facets.data(), lit.facets.size() * sizeof(MsWaveFacet));
        amplitudes_ =
            Upload(lit.amplitudes.data(), lit.amplitudes.size() * sizeof(MsWaveAmplitude));
        k_ = Upload(lit.k.data(), lit.k.size() * sizeof(double));
        loaded_ = true;
    }

    void Evaluate(const WaveRows& work, std::vector<MsCx>& out) override {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!loaded_) throw std::logic_error("OpenCL wave kernel: Evaluate before Load");
        const MsWaveParams& p = params_;
        const std::size_t items = work.rows.size() * static_cast<std::size_t>(p.n_sub) *
                                  static_cast<std::size_t>(p.n_sub) *
                                  static_cast<std::size_t>(p.n_lambda);
        out.assign(2 * items, MsCxMake(0.0, 0.0));
        if (items == 0) return;
        if (items > std::numeric_limits<cl_uint>::max() / 2) {
            throw InvalidArgument(fmt::format(
                "OpenCL wave kernel: {} work-items in one batch, more than 32-bit ids allow",
                items));
        }
        Buffer list = Upload(work.list.data(), work.list.size() * sizeof(std::uint32_t));
        Buffer rows = Upload(work.rows.data(), work.rows.size() * sizeof(MsWaveRow));
        cl_int status = CL_SUCCESS;
        Buffer result(clCreateBuffer(cl_.context.get(), CL_MEM_WRITE_ONLY, 2 * items * sizeof(MsCx),
                                     nullptr, &status));
        Check(status, "clCreateBuffer(wave output)");
        const cl_uint n_items = static_cast<cl_uint>(items);
        cl_kernel k = kernel_.get();
        cl_mem args[6] = {facets_.get(), amplitudes_.get(), k_.get(),
                          list.get(),    rows.get(),        result.get()};
        Check(clSetKernelArg(k, 0, sizeof(MsWaveParams), &p), "clSetKernelArg(params)");
        Check(clSetKernelArg(k, 1, sizeof(cl_mem), &args[0]), "clSetKernelArg(facets)");
        Check(clSetKernelArg(k, 2, sizeof(cl_mem), &args[1]), "clSetKernelArg(amplitudes)");
        Check(clSetKernelArg(k, 3, sizeof(cl_mem), &args[2]), "clSetKernelArg(k)");
        Check(clSetKernelArg(k, 4, sizeof(cl_mem), &args[3]), "clSetKernelArg(list)");
        Check(clSetKernelArg(k, 5, sizeof(cl_mem), &args[4]), "clSetKernelArg(rows)");
        Check(clSetKernelArg(k, 6, sizeof(cl_uint), &n_items), "clSetKernelArg(n_items)");
        Check(clSetKernelArg(k, 7, sizeof(cl_mem), &args[5]), "clSetKernelArg(out)");
        const std::size_t global = (items + local_size_ - 1) / local_size_ * local_size_;
        Check(clEnqueueNDRangeKernel(cl_.queue.get(), k, 1, nullptr, &global, &local_size_, 0,
                                     nullptr, nullptr),
              "clEnqueueNDRangeKernel(wave_rows)");
        Check(clEnqueueReadBuffer(cl_.queue.get(), result.get(), CL_TRUE, 0,
                                  2 * items * sizeof(MsCx), out.data(), 0, nullptr, nullptr),
              "clEnqueueReadBuffer(wave output)");
    }

    void OrderSums(const std::vector<MsOrderItem>& items, const std::vector<std::uint8_t>& flags,
                   std::vector<MsCx>& out) override {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!loaded_) throw std::logic_error("OpenCL wave kernel: OrderSums before Load");
        const auto n_facets = static_cast<cl_uint>(params_.n_facets);
        out.assign(items.size() * MS_ORDER_SUMS, MsCxMake(0.0, 0.0));
        if (items.empty() || n_facets == 0) return;
        if (items.size() > std::numeric_limits<cl_uint>::max() / MS_ORDER_SUMS) {
            throw InvalidArgument(fmt::format(
                "OpenCL wave kernel: {} order items in one batch, more than 32-bit ids allow",
                items.size()));
        }
        Buffer item_buffer = Upload(items.data(), items.size() * sizeof(MsOrderItem));
        Buffer flag_buffer = Upload(flags.data(), flags.size());
        cl_int status = CL_SUCCESS;
        const std::size_t bytes = out.size() * sizeof(MsCx);
        Buffer result(
            clCreateBuffer(cl_.context.get(), CL_MEM_WRITE_ONLY, bytes, nullptr, &status));
        Check(status, "clCreateBuffer(order sums)");
        const auto n_items = static_cast<cl_uint>(items.size());
        cl_kernel k = orders_kernel_.get();
        cl_mem args[5] = {item_buffer.get(), facets_.get(), amplitudes_.get(), flag_buffer.get(),
                          result.get()};
        Check(clSetKernelArg(k, 0, sizeof(cl_mem), &args[0]), "clSetKernelArg(items)");
        Check(clSetKernelArg(k, 1, sizeof(cl_uint), &n_items), "clSetKernelArg(n_items)");
        Check(clSetKernelArg(k, 2, sizeof(cl_mem), &args[1]), "clSetKernelArg(facets)");
        Check(clSetKernelArg(k, 3, sizeof(cl_mem), &args[2]), "clSetKernelArg(amplitudes)");
        Check(clSetKernelArg(k, 4, sizeof(cl_mem), &args[3]), "clSetKernelArg(flags)");
        Check(clSetKernelArg(k, 5, sizeof(cl_uint), &n_facets), "clSetKernelArg(n_facets)");
        Check(clSetKernelArg(k, 6, sizeof(cl_mem), &args[4]), "clSetKernelArg(out)");
        const std::size_t global =
            (items.size() + orders_local_size_ - 1) / orders_local_size_ * orders_local_size_;
        Check(clEnqueueNDRangeKernel(cl_.queue.get(), k, 1, nullptr, &global, &orders_local_size_,
                                     0, nullptr, nullptr),
              "clEnqueueNDRangeKernel(order_sums)");
        Check(clEnqueueReadBuffer(cl_.queue.get(), result.get(), CL_TRUE, 0, bytes, out.data(), 0,
                                  nullptr, nullptr),
              "clEnqueueReadBuffer(order sums)");
    }

  private:
    Buffer Upload(const void* data, std::size_t bytes) {
        return ReadOnlyBuffer(cl_.context.get(), data, bytes, "clCreateBuffer(wave input)");
    }

    OpenDevice cl_;
    Program program_;
    Kernel kernel_, orders_kernel_;
    std::size_t local_size_ = kLocalSize, orders_local_size_ = kLocalSize;
    // The slice Load gave.
    MsWaveParams params_{};
    Buffer facets_, amplitudes_, k_;
    bool loaded_ = false;
    std::mutex mutex_;
};

}  // namespace

std::unique_ptr<WaveKernel> MakeOpenClWaveKernel(const std::string& device) {
    return std::make_unique<OpenClWaveKernel>(device);
}

bool OpenClAvailable() { return true; }

std::vector<std::string> ListOpenClDevices() {
    std::vector<std::string> lines;
    try {
        for (const DeviceEntry& entry : EnumerateDevices()) lines.push_back(entry.Line());
    } catch (const Error& e) {
        return {e.what()};
    }
    if (lines.empty()) lines.push_back("no OpenCL device found (no platform has a device)");
    return lines;
}

std::unique_ptr<TraceBackend> MakeOpenClBackend(const TraceScene& scene,
                                                const std::string& device) {
    return std::make_unique<OpenClBackend>(scene, device);
}

}  // namespace microscatter::bsdf::detail
