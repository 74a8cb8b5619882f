#include "microscatter/microgeom/io.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "microscatter/core/error.h"

namespace microscatter::microgeom {
namespace {

namespace fs = std::filesystem;

class IoTest : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        // Parameterised names hold '/': flatten them to one folder level.
        std::string name =
            std::string("microgeom_io_") + info->test_suite_name() + "_" + info->name();
        std::replace(name.begin(), name.end(), '/', '_');
        dir_ = fs::path(::testing::TempDir()) / name;
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string Path(const std::string& name) const { return (dir_ / name).string(); }
    std::string WriteText(const std::string& name, const std::string& content) const {
        const std::string p = Path(name);
        std::ofstream(p, std::ios::binary) << content;
        return p;
    }
    std::vector<std::string> Files() const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(dir_))
            names.push_back(e.path().filename().string());
        return names;
    }
    fs::path dir_;
};

// Outward-oriented unit cube (counter-clockwise seen from outside).
Mesh Cube() {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                   {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    m.triangles = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                   {3, 7, 6}, {3, 6, 2}, {0, 4, 7}, {0, 7, 3}, {1, 2, 6}, {1, 6, 5}};
    m.source = "cube";
    return m;
}

// The cube with every coordinate perturbed to a float that needs all 24
// mantissa bits (and a few extreme magnitudes), with unit normals.
Mesh AwkwardCube() {
    Mesh m = Cube();
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> jitter(-1e-3f, 1e-3f);
    for (Vec3f& p : m.positions) {
        p = {p.x * 3.1415927f + jitter(rng), p.y * 2.7182817f + jitter(rng),
             p.z * 1.4142135f + jitter(rng)};
    }
    m.positions[0].z = -1.1754944e-38f;  // the smallest normal float, negative
    m.positions[1].x = 1.0e7f + 1.0f;
    for (const Vec3f& p : m.positions) {
        const double cx = p.x - 1.57, cy = p.y - 1.36, cz = p.z - 0.71;
        const double len = std::sqrt(cx * cx + cy * cy + cz * cz);
        m.normals.push_back({static_cast<float>(cx / len), static_cast<float>(cy / len),
                             static_cast<float>(cz / len)});
    }
    m.normal_kind = NormalKind::kAngleWeighted;
    m.tiling.tile = {-0.25, 0.125, 3.5, 2.0000000000000004};
    m.tiling.periodic = true;
    return m;
}

bool SameBits(const Vec3f& a, const Vec3f& b) { return std::memcmp(&a, &b, sizeof(Vec3f)) == 0; }

void ExpectSameMesh(const Mesh& expected, const Mesh& actual, bool normals) {
    ASSERT_EQ(expected.positions.size(), actual.positions.size());
    ASSERT_EQ(expected.triangles.size(), actual.triangles.size());
    for (std::size_t v = 0; v < expected.positions.size(); ++v) {
        EXPECT_TRUE(SameBits(expected.positions[v], actual.positions[v])) << "vertex " << v;
    }
    for (std::size_t f = 0; f < expected.triangles.size(); ++f) {
        EXPECT_EQ(expected.triangles[f], actual.triangles[f]) << "face " << f;
    }
    if (normals) {
        ASSERT_EQ(expected.normals.size(), actual.normals.size());
        for (std::size_t v = 0; v < expected.normals.size(); ++v) {
            EXPECT_TRUE(SameBits(expected.normals[v], actual.normals[v])) << "normal " << v;
        }
        EXPECT_EQ(actual.normal_kind, NormalKind::kAngleWeighted);
    }
}

double Area(const Mesh& m) {
    double area = 0;
    for (const Triangle& t : m.triangles) {
        const Vec3f &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
        const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
        const double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
        const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
        area += 0.5 * std::sqrt(nx * nx + ny * ny + nz * nz);
    }
    return area;
}

// z component of the triangle's (unnormalised) normal.
double NormalZ(const Mesh& m, const Triangle& t) {
    const Vec3f &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

void ExpectError(const std::string& path, const std::vector<std::string>& parts) {
    try {
        ReadMesh(path);
        ADD_FAILURE() << "no error for " << path;
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path), std::string::npos) << msg;
        for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg;
    }
}

// ---------------------------------------------------------------------------
// Formats

TEST_F(IoTest, FormatByExtensionIgnoresCase) {
    EXPECT_EQ(MeshFormatFromPath("a/b.obj"), MeshFormat::kObj);
    EXPECT_EQ(MeshFormatFromPath("B.PLY"), MeshFormat::kPly);
    EXPECT_EQ(MeshFormatFromPath("c.Stl"), MeshFormat::kStl);
    EXPECT_EQ(MeshFormatFromPath("d.oFf"), MeshFormat::kOff);
    try {
        MeshFormatFromPath("mesh.xyz");
        FAIL() << "expected InvalidArgument";
    } catch (const InvalidArgument& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("mesh.xyz"), std::string::npos) << m;
        for (const char* ext : {".obj", ".ply", ".stl", ".off"}) {
            EXPECT_NE(m.find(ext), std::string::npos) << m;
        }
    }
    EXPECT_THROW(WriteMesh(Path("mesh"), Cube()), InvalidArgument);
    EXPECT_TRUE(Files().empty());
}

struct FormatCase {
    const char* file;
    bool binary;
    bool has_normals;  // the format stores per-vertex normals
    bool has_tiling;   // the format keeps the tiling comment
};

class RoundTrip : public IoTest, public ::testing::WithParamInterface<FormatCase> {};

TEST_P(RoundTrip, PositionsNormalsAndTilingAreExact) {
    const FormatCase& c = GetParam();
    const Mesh mesh = AwkwardCube();
    const std::string path = Path(c.file);
    WriteOptions w;
    w.binary = c.binary;
    WriteMesh(path, mesh, w);
    ReadReport report;
    const Mesh back = ReadMesh(path, {}, &report);
    EXPECT_EQ(back.source, path);
    EXPECT_FALSE(report.validation.has_errors()) << report.validation.Summary();
    EXPECT_TRUE(report.validation.closed());
    if (MeshFormatFromPath(path) == MeshFormat::kStl) {
        // STL keeps no indices: the reader welds corners in first-seen order.
        ASSERT_EQ(back.triangles.size(), mesh.triangles.size());
        EXPECT_EQ(back.positions.size(), mesh.positions.size());
        for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
            for (int k = 0; k < 3; ++k) {
                EXPECT_TRUE(SameBits(mesh.positions[mesh.triangles[f][k]],
                                     back.positions[back.triangles[f][k]]))
                    << "face " << f << " corner " << k;
            }
        }
        EXPECT_TRUE(back.normals.empty());
    } else {
        ExpectSameMesh(mesh, back, c.has_normals);
    }
    if (c.has_tiling) {
        EXPECT_EQ(back.tiling.tile.min_x, mesh.tiling.tile.min_x);
        EXPECT_EQ(back.tiling.tile.min_y, mesh.tiling.tile.min_y);
        EXPECT_EQ(back.tiling.tile.max_x, mesh.tiling.tile.max_x);
        EXPECT_EQ(back.tiling.tile.max_y, mesh.tiling.tile.max_y);
        EXPECT_TRUE(back.tiling.periodic);
    } else {
        EXPECT_FALSE(back.tiling.periodic);
    }
    // Without normals requested, none come back.
    WriteOptions no_normals = w;
    no_normals.normals = false;
    WriteMesh(path, mesh, no_normals);
    const Mesh plain = ReadMesh(path);
    EXPECT_TRUE(plain.normals.empty());
    EXPECT_EQ(plain.normal_kind, NormalKind::kNone);
    // Only the final file is left: no temporaries.
    EXPECT_EQ(Files(), std::vector<std::string>{c.file});
}

INSTANTIATE_TEST_SUITE_P(AllFormats, RoundTrip,
                         ::testing::Values(FormatCase{"m.ply", true, true, true},
                                           FormatCase{"m_ascii.ply", false, true, true},
                                           FormatCase{"m.obj", false, true, true},
                                           FormatCase{"m.off", false, true, true},
                                           FormatCase{"m.stl", true, false, false},
                                           FormatCase{"m_ascii.stl", false, false, false}),
                         [](const ::testing::TestParamInfo<FormatCase>& p) {
                             std::string n = p.param.file;
                             for (char& ch : n) {
                                 if (ch == '.') ch = '_';
                             }
                             return n;
                         });

// `microgeom info` says a patch is not tileable only when its file records
// an open tiling; without the record (STL, other writers) it does not know.
TEST_F(IoTest, ReportSaysWhetherTheFileRecordsTheTiling) {
    Mesh open = Cube();
    open.tiling.tile = {0.0, 0.0, 1.0, 1.0};
    open.tiling.periodic = false;
    Mesh periodic = open;
    periodic.tiling.periodic = true;
    WriteOptions ascii;
    ascii.binary = false;
    for (const std::string name : {"m.ply", "m_ascii.ply", "m.obj", "m.off", "m.stl"}) {
        const bool stl = name == "m.stl";
        for (const Mesh* mesh : {&open, &periodic}) {
            WriteMesh(Path(name), *mesh, name == "m_ascii.ply" ? ascii : WriteOptions{});
            ReadReport report;
            report.tiling_recorded = stl;  // must be overwritten
            const Mesh back = ReadMesh(Path(name), {}, &report);
            EXPECT_EQ(report.tiling_recorded, !stl) << name;
            EXPECT_EQ(back.tiling.periodic, mesh->tiling.periodic && !stl) << name;
        }
    }
    const std::string foreign = WriteText(
        "foreign.ply",
        "ply\nformat ascii 1.0\ncomment written elsewhere\nelement vertex 3\n"
        "property float x\nproperty float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    ReadReport report;
    report.tiling_recorded = true;
    const Mesh back = ReadMesh(foreign, {}, &report);
    EXPECT_FALSE(report.tiling_recorded);
    EXPECT_FALSE(back.tiling.periodic);
}

TEST_F(IoTest, BinaryPlyIsDefaultAndAsciiIsText) {
    const Mesh mesh = Cube();
    WriteMesh(Path("b.ply"), mesh);
    WriteOptions ascii;
    ascii.binary = false;
    WriteMesh(Path("a.ply"), mesh, ascii);
    std::ifstream b(Path("b.ply")), a(Path("a.ply"));
    std::stringstream bs, as;
    bs << b.rdbuf();
    as << a.rdbuf();
    EXPECT_NE(bs.str().find("format binary_little_endian 1.0"), std::string::npos);
    EXPECT_NE(as.str().find("format ascii 1.0"), std::string::npos);
    // 8 vertices x 12 bytes + 12 faces x 13 bytes after the header.
    const std::size_t header = bs.str().find("end_header\n") + 11;
    EXPECT_EQ(bs.str().size() - header, 8u * 12u + 12u * 13u);
}

TEST_F(IoTest, PlyFromOtherWritersBigEndianDoublesExtraProperties) {
    // A big-endian PLY with double coordinates, a colour, an int-indexed quad
    // and an extra element, as other tools write them.
    std::string data =
        "ply\r\nformat binary_big_endian 1.0\r\ncomment from elsewhere\r\n"
        "element vertex 4\r\nproperty double x\r\nproperty double y\r\nproperty double z\r\n"
        "property uchar red\r\n"
        "element face 1\r\nproperty uchar flags\r\nproperty list uchar int vertex_index\r\n"
        "element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\n"
        "end_header\r\n";
    auto put = [&](const void* p, std::size_t n) {
        const char* c = static_cast<const char*>(p);
        for (std::size_t i = 0; i < n; ++i) data.push_back(c[n - 1 - i]);  // to big endian
    };
    const double xyz[4][3] = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
    for (const auto& v : xyz) {
        for (double c : v) put(&c, 8);
        data.push_back('\x7f');
    }
    data.push_back('\x01');  // flags
    data.push_back('\x04');
    for (std::int32_t i : {0, 1, 2, 3}) put(&i, 4);
    for (std::int32_t i : {0, 1}) put(&i, 4);
    const std::string path = WriteText("other.ply", data);
    ReadReport report;
    const Mesh m = ReadMesh(path, {}, &report);
    ASSERT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.positions[1].x, 2.0f);
    EXPECT_EQ(m.positions[2].y, 1.0f);
    ASSERT_EQ(m.triangles.size(), 2u);
    EXPECT_DOUBLE_EQ(Area(m), 2.0);
    EXPECT_EQ(report.format, MeshFormat::kPly);
    EXPECT_FALSE(report.notes.empty());
    // Not written here: the tiling is the lateral extent, not periodic.
    EXPECT_EQ(m.tiling.tile.max_x, 2.0);
    EXPECT_FALSE(m.tiling.periodic);
}

TEST_F(IoTest, PlyFacesBeforeVerticesAndNegativeIndices) {
    // Native (little-endian) binary with faces listed first: the quad is
    // triangulated once the vertices are known.
    std::string header =
        "ply\nformat binary_little_endian 1.0\n"
        "element face 1\nproperty list uchar int vertex_indices\n"
        "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
        "end_header\n";
    std::string data = header;
    auto put = [&](const void* p, std::size_t n) { data.append(static_cast<const char*>(p), n); };
    data.push_back('\x04');
    for (std::int32_t i : {0, 1, 2, 3}) put(&i, 4);
    const float xyz[4][3] = {{0, 0, 0}, {2, -0.5f, 0}, {4, 0, 0}, {2, 0.5f, 0}};
    for (const auto& v : xyz) put(v, 12);
    const Mesh m = ReadMesh(WriteText("faces_first.ply", data));
    ASSERT_EQ(m.triangles.size(), 2u);
    EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 3}));  // shorter diagonal, as in OBJ
    EXPECT_DOUBLE_EQ(Area(m), 2.0);
    // A negative index is an error naming the face.
    std::string bad = header;
    bad.push_back('\x03');
    for (std::int32_t i : {0, -1, 2}) bad.append(reinterpret_cast<const char*>(&i), 4);
    for (const auto& v : xyz) bad.append(reinterpret_cast<const char*>(v), 12);
    ExpectError(WriteText("negative.ply", bad), {"face 0", "-1"});
}

TEST_F(IoTest, ObjStatementsNegativeIndicesAndSlashForms) {
    const std::string path = WriteText("forms.obj",
                                       "# a comment\n"
                                       "mtllib x.mtl\no thing\ng group\ns off\n"
                                       "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1.0\n"
                                       "vt 0 0\nvn 0 0 1\n"
                                       "usemtl red\n"
                                       "f 1/1/1 2/1/1 3/1/1\n"
                                       "f -4//1 -2//1 -1//1\n"
                                       "l 1 2\n");
    ReadReport report;
    const Mesh m = ReadMesh(path, {}, &report);
    ASSERT_EQ(m.triangles.size(), 2u);
    EXPECT_EQ(m.triangles[1], (Triangle{0, 2, 3}));
    ASSERT_EQ(m.normals.size(), 4u);
    EXPECT_EQ(m.normals[3].z, 1.0f);
    bool noted_line = false;
    for (const std::string& n : report.notes) noted_line |= n.find("line") != std::string::npos;
    EXPECT_TRUE(noted_line);
}

TEST_F(IoTest, ObjNormalsThatDifferPerCornerAreDroppedWithANote) {
    const std::string path = WriteText("hard.obj",
                                       "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                       "vn 0 0 1\nvn 0 0.6 0.8\n"
                                       "f 1//1 2//1 3//1\nf 1//2 3//2 4//2\n");
    ReadReport report;
    const Mesh m = ReadMesh(path, {}, &report);
    EXPECT_TRUE(m.normals.empty());
    ASSERT_FALSE(report.notes.empty());
    EXPECT_NE(report.notes.back().find("different normals"), std::string::npos);
}

// ---------------------------------------------------------------------------
// Triangulation of polygons

TEST_F(IoTest, QuadsAreSplitAlongTheShorterDiagonalKeepingOrientation) {
    // A long thin rhombus: diagonal 0-2 has length 4, diagonal 1-3 length 1.
    const std::string obj =
        WriteText("quad.obj", "v 0 0 0\nv 2 -0.5 0\nv 4 0 0\nv 2 0.5 0\nf 1 2 3 4\n");
    ReadReport report;
    const Mesh m = ReadMesh(obj, {}, &report);
    ASSERT_EQ(m.triangles.size(), 2u);
    EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 3}));
    EXPECT_EQ(m.triangles[1], (Triangle{1, 2, 3}));
    for (const Triangle& t : m.triangles) EXPECT_GT(NormalZ(m, t), 0.0);
    EXPECT_DOUBLE_EQ(Area(m), 2.0);
    ASSERT_FALSE(report.notes.empty());
    EXPECT_NE(report.notes[0].find("1 quads"), std::string::npos) << report.notes[0];

    // The same quad in OFF and ASCII PLY: the same triangles.
    const std::string off =
        WriteText("quad.off", "OFF\n4 1 0\n0 0 0\n2 -0.5 0\n4 0 0\n2 0.5 0\n4 0 1 2 3\n");
    EXPECT_EQ(ReadMesh(off).triangles, m.triangles);
    const std::string ply = WriteText(
        "quad.ply",
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty "
        "float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n2 -0.5 0\n4 0 0\n2 0.5 0\n4 0 1 2 3\n");
    EXPECT_EQ(ReadMesh(ply).triangles, m.triangles);
}

TEST_F(IoTest, ConcaveQuadUsesTheDiagonalInside) {
    // An arrowhead: vertex 3 is reflex, so only diagonal 1-3 (length 2.5)
    // lies inside, although 0-2 (length 2) is shorter.
    const std::string path =
        WriteText("dart.obj", "v 0 0 0\nv 1 -3 0\nv 2 0 0\nv 1 -0.5 0\nf 1 2 3 4\n");
    const Mesh m = ReadMesh(path, ReadOptions{});
    ASSERT_EQ(m.triangles.size(), 2u);
    EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 3}));
    EXPECT_EQ(m.triangles[1], (Triangle{1, 2, 3}));
    for (const Triangle& t : m.triangles) EXPECT_GT(NormalZ(m, t), 0.0);
    // Area of the dart: triangle (0,1,2) minus triangle (0,3,2).
    EXPECT_NEAR(Area(m), 3.0 - 0.5, 1e-12);
}

TEST_F(IoTest, NonConvexPolygonIsEarClipped) {
    // An L-shaped hexagon (area 3) with a reflex corner at vertex 4,
    // counter-clockwise in xy: a fan from vertex 1 would leave the polygon.
    const std::string path = WriteText("l.obj",
                                       "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\n"
                                       "f 1 2 3 4 5 6\n");
    const Mesh m = ReadMesh(path);
    ASSERT_EQ(m.triangles.size(), 4u);
    for (const Triangle& t : m.triangles) EXPECT_GT(NormalZ(m, t), 0.0);
    EXPECT_NEAR(Area(m), 3.0, 1e-12);
    // The same polygon facing down (reversed order) stays facing down.
    const std::string down = WriteText("l_down.obj",
                                       "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\n"
                                       "f 6 5 4 3 2 1\n");
    const Mesh d = ReadMesh(down);
    for (const Triangle& t : d.triangles) EXPECT_LT(NormalZ(d, t), 0.0);
    EXPECT_NEAR(Area(d), 3.0, 1e-12);
}

// ---------------------------------------------------------------------------
// Validation

TEST(Validate, ClosedCubeIsClean) {
    const ValidationReport r = Validate(Cube());
    EXPECT_TRUE(r.defects.empty()) << r.Summary();
    EXPECT_TRUE(r.closed());
    EXPECT_EQ(r.boundary_edge_count, 0u);
    EXPECT_EQ(r.component_count, 1u);
    EXPECT_EQ(r.vertex_count, 8u);
    EXPECT_EQ(r.triangle_count, 12u);
    EXPECT_NE(r.Summary().find("closed"), std::string::npos);
}

TEST(Validate, OpenCubeHasBoundaryEdgesAsWarnings) {
    Mesh m = Cube();
    m.triangles.erase(m.triangles.begin() + 2, m.triangles.begin() + 4);  // no top
    const ValidationReport r = Validate(m);
    EXPECT_FALSE(r.closed());
    EXPECT_EQ(r.boundary_edge_count, 4u);
    ASSERT_EQ(r.count(DefectKind::kBoundaryEdge), 4u);
    EXPECT_FALSE(r.has_errors()) << r.Summary();
    EXPECT_TRUE(r.has_warnings());
    // The top vertices 4..7 bound the hole.
    for (const DefectLocation& l : r.find(DefectKind::kBoundaryEdge)->locations) {
        EXPECT_GE(l.vertex, 4u);
        EXPECT_GE(l.other_vertex, 4u);
        EXPECT_EQ(l.position.z, 1.0f);
    }
}

TEST(Validate, EdgeSharedByThreeFacesIsNonManifold) {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0.5f, 1, 0}, {0.5f, -1, 0}, {0.5f, 0, 1}};
    m.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
    const ValidationReport r = Validate(m);
    ASSERT_EQ(r.count(DefectKind::kNonManifoldEdge), 1u) << r.Summary();
    const DefectLocation& l = r.find(DefectKind::kNonManifoldEdge)->locations.at(0);
    EXPECT_EQ(l.vertex, 0u);
    EXPECT_EQ(l.other_vertex, 1u);
    EXPECT_FLOAT_EQ(l.position.x, 0.5f);
    EXPECT_TRUE(r.has_errors());
    EXPECT_NE(r.Summary().find("non-manifold edge"), std::string::npos);
}

TEST(Validate, FlippedFaceIsInconsistentOrientation) {
    Mesh m = Cube();
    std::swap(m.triangles[5][1], m.triangles[5][2]);
    const ValidationReport r = Validate(m);
    const Defect* d = r.find(DefectKind::kInconsistentOrientation);
    ASSERT_NE(d, nullptr) << r.Summary();
    EXPECT_EQ(d->count, 3u);  // the three edges of the flipped face
    for (const DefectLocation& l : d->locations) {
        EXPECT_TRUE(l.face == 5 || l.other_face == 5) << l.face << " " << l.other_face;
    }
    EXPECT_TRUE(r.has_errors());
    EXPECT_EQ(r.count(DefectKind::kNonManifoldEdge), 0u);
}

TEST(Validate, NanVertexIsAnError) {
    Mesh m = Cube();
    m.positions[6].y = std::numeric_limits<float>::quiet_NaN();
    m.positions[2].z = std::numeric_limits<float>::infinity();
    const ValidationReport r = Validate(m);
    ASSERT_EQ(r.count(DefectKind::kNonFiniteVertex), 2u);
    EXPECT_EQ(r.find(DefectKind::kNonFiniteVertex)->locations[0].vertex, 2u);
    EXPECT_EQ(r.find(DefectKind::kNonFiniteVertex)->locations[1].vertex, 6u);
    EXPECT_TRUE(r.has_errors());
    EXPECT_EQ(r.count(DefectKind::kDegenerateFace), 0u);  // not tested on non-finite faces
}

TEST(Validate, ZeroAreaFaceIsAWarning) {
    // A fan of two triangles plus a sliver whose corners are collinear.
    Mesh m;
    m.positions = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {1, 0, 0}};
    m.triangles = {{0, 4, 2}, {4, 1, 2}, {0, 2, 3}, {0, 1, 4}};
    const ValidationReport r = Validate(m);
    ASSERT_EQ(r.count(DefectKind::kDegenerateFace), 1u) << r.Summary();
    EXPECT_EQ(r.find(DefectKind::kDegenerateFace)->locations[0].face, 3u);
    EXPECT_FLOAT_EQ(r.find(DefectKind::kDegenerateFace)->locations[0].position.x, 1.0f);
    EXPECT_EQ(DefectSeverity(DefectKind::kDegenerateFace), Severity::kWarning);
    // A nearly flat face is not degenerate: the test is exact.
    m.positions[4].y = 1e-30f;
    EXPECT_EQ(Validate(m).count(DefectKind::kDegenerateFace), 0u);
}

TEST(Validate, DuplicateCollapsedOutOfRangeAndNonManifoldVertex) {
    Mesh m;
    // Two triangles touching only at vertex 0 (a bowtie), then a duplicate
    // of the first (reversed), a collapsed face and an out-of-range index.
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}, {5, 5, 5}};
    m.triangles = {{0, 1, 2}, {0, 3, 4}, {2, 1, 0}, {1, 1, 2}, {0, 1, 9}};
    const ValidationReport r = Validate(m);
    ASSERT_EQ(r.count(DefectKind::kNonManifoldVertex), 1u) << r.Summary();
    EXPECT_EQ(r.find(DefectKind::kNonManifoldVertex)->locations[0].vertex, 0u);
    ASSERT_EQ(r.count(DefectKind::kDuplicateFace), 1u);
    EXPECT_EQ(r.find(DefectKind::kDuplicateFace)->locations[0].face, 2u);
    EXPECT_EQ(r.find(DefectKind::kDuplicateFace)->locations[0].other_face, 0u);
    ASSERT_EQ(r.count(DefectKind::kCollapsedFace), 1u);
    EXPECT_EQ(r.find(DefectKind::kCollapsedFace)->locations[0].face, 3u);
    ASSERT_EQ(r.count(DefectKind::kIndexOutOfRange), 1u);
    EXPECT_EQ(r.find(DefectKind::kIndexOutOfRange)->locations[0].vertex, 9u);
    ASSERT_EQ(r.count(DefectKind::kUnreferencedVertex), 1u);  // vertex 5
    EXPECT_EQ(r.find(DefectKind::kUnreferencedVertex)->locations[0].vertex, 5u);
    EXPECT_EQ(r.component_count, 1u);  // joined at vertex 0
    // Errors come before warnings in the report.
    EXPECT_EQ(r.defects.front().severity, Severity::kError);
    EXPECT_EQ(r.defects.back().severity, Severity::kWarning);
}

TEST(Validate, CoincidentVerticesAndComponents) {
    Mesh a = Cube();
    Mesh m = a;
    for (const Vec3f& p : a.positions) m.positions.push_back({p.x + 3, p.y, p.z});
    for (const Triangle& t : a.triangles) m.triangles.push_back({t[0] + 8, t[1] + 8, t[2] + 8});
    EXPECT_EQ(Validate(m).component_count, 2u);
    EXPECT_EQ(Validate(m).count(DefectKind::kCoincidentVertices), 0u);
    m.positions[9] = m.positions[2];       // vertex 9 now sits on vertex 2 (second cube deformed)
    m.positions[8] = {-0.0f, 0.0f, 0.0f};  // -0 equals +0 (vertex 0)
    const ValidationReport r = Validate(m);
    const Defect* d = r.find(DefectKind::kCoincidentVertices);
    ASSERT_NE(d, nullptr) << r.Summary();
    ASSERT_EQ(d->count, 2u);
    EXPECT_EQ(d->locations[0].vertex, 0u);
    EXPECT_EQ(d->locations[0].other_vertex, 8u);
    EXPECT_EQ(d->locations[1].vertex, 2u);
    EXPECT_EQ(d->locations[1].other_vertex, 9u);
    EXPECT_FALSE(r.has_errors()) << r.Summary();
}

TEST(Validate, BadNormals) {
    Mesh m = Cube();
    m.normals.assign(8, Vec3f{0, 0, 1});
    EXPECT_EQ(Validate(m).count(DefectKind::kBadNormals), 0u);
    m.normals[3] = {0, 0, 0};
    EXPECT_EQ(Validate(m).count(DefectKind::kBadNormals), 1u);
    m.normals.resize(5);
    EXPECT_TRUE(Validate(m).has_errors());
}

// ---------------------------------------------------------------------------
// Validation on load and repair

TEST_F(IoTest, ReadFailsOnUnusableMeshWithTheReport) {
    Mesh m = Cube();
    std::swap(m.triangles[5][1], m.triangles[5][2]);
    const std::string path = Path("flipped.ply");
    WriteMesh(path, m);
    try {
        ReadMesh(path);
        FAIL() << "expected DataError";
    } catch (const DataError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path), std::string::npos) << msg;
        EXPECT_NE(msg.find("inconsistent orientation"), std::string::npos) << msg;
        EXPECT_NE(msg.find("repair"), std::string::npos) << msg;
    }
    // Without validation it loads as it is.
    ReadOptions raw;
    raw.validate = false;
    EXPECT_EQ(ReadMesh(path, raw).triangles[5], m.triangles[5]);
    // With repair it loads fixed.
    ReadOptions fix;
    fix.repair = true;
    ReadReport report;
    const Mesh fixed = ReadMesh(path, fix, &report);
    EXPECT_TRUE(report.repaired);
    EXPECT_EQ(report.repair.flipped_faces, 1u) << report.repair.Summary();
    EXPECT_TRUE(report.validation.defects.empty()) << report.validation.Summary();
    EXPECT_TRUE(report.validation.closed());
}

TEST_F(IoTest, ReadFailsOnNanAndNonManifold) {
    const std::string nan = WriteText("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n");
    try {
        ReadMesh(nan);
        FAIL();
    } catch (const DataError& e) {
        EXPECT_NE(std::string(e.what()).find("non-finite vertex"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("vertex 2"), std::string::npos) << e.what();
    }
    const std::string fin = WriteText(
        "fin.obj",
        "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.5 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
    EXPECT_THROW(ReadMesh(fin), DataError);
}

TEST_F(IoTest, WarningsDoNotStopReading) {
    Mesh m = Cube();
    m.triangles.pop_back();            // open
    m.positions.push_back({5, 5, 5});  // unreferenced
    const std::string path = Path("open.obj");
    WriteMesh(path, m);
    ReadReport report;
    const Mesh back = ReadMesh(path, {}, &report);
    EXPECT_EQ(back.triangles.size(), 11u);
    EXPECT_FALSE(report.validation.closed());
    EXPECT_EQ(report.validation.boundary_edge_count, 3u);
    EXPECT_EQ(report.validation.count(DefectKind::kUnreferencedVertex), 1u);
    EXPECT_FALSE(report.repaired);
}

TEST(Repair, FixesFlippedFace) {
    Mesh m = Cube();
    std::swap(m.triangles[7][0], m.triangles[7][1]);
    const RepairReport r = Repair(m);
    EXPECT_EQ(r.flipped_faces, 1u) << r.Summary();
    EXPECT_TRUE(r.changed());
    const ValidationReport v = Validate(m);
    EXPECT_TRUE(v.defects.empty()) << v.Summary();
    EXPECT_TRUE(v.closed());
    EXPECT_EQ(m.source, "cube");
}

TEST(Repair, FixesEveryFaceFlippedByOrientingOutward) {
    Mesh m = Cube();
    for (Triangle& t : m.triangles) std::swap(t[1], t[2]);  // consistently inward
    EXPECT_FALSE(Validate(m).has_errors());
    const RepairReport r = Repair(m);
    EXPECT_EQ(r.flipped_faces, 12u) << r.Summary();
    // Outward now: the top faces point up.
    int up = 0;
    for (const Triangle& t : m.triangles) up += NormalZ(m, t) > 0;
    EXPECT_EQ(up, 2);
}

TEST(Repair, OpenPatchFacesUp) {
    // Two triangles of a patch, one of them flipped (it is the first, so a
    // naive "keep the first face" orientation would turn the patch down).
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.1f}, {0, 1, 0}, {2, 0, 0}, {2, 1, 0}};
    m.triangles = {{0, 2, 1}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}};
    m.tiling.tile = {0, 0, 2, 1};
    const RepairReport r = Repair(m);
    EXPECT_EQ(r.flipped_faces, 1u) << r.Summary();
    for (const Triangle& t : m.triangles) EXPECT_GT(NormalZ(m, t), 0.0);
    EXPECT_EQ(m.tiling.tile.max_x, 2.0);
    EXPECT_FALSE(Validate(m).has_errors());
}

TEST(Repair, WeldsDuplicateVerticesOfATriangleSoup) {
    const Mesh cube = Cube();
    Mesh soup;
    for (const Triangle& t : cube.triangles) {
        const auto base = static_cast<std::uint32_t>(soup.positions.size());
        for (std::uint32_t v : t) soup.positions.push_back(cube.positions[v]);
        soup.triangles.push_back({base, base + 1, base + 2});
    }
    const ValidationReport before = Validate(soup);
    EXPECT_EQ(before.count(DefectKind::kCoincidentVertices), 36u - 8u);
    EXPECT_EQ(before.boundary_edge_count, 36u);
    EXPECT_EQ(before.component_count, 12u);
    const RepairReport r = Repair(soup);
    EXPECT_EQ(r.merged_vertices, 28u) << r.Summary();
    EXPECT_EQ(soup.positions.size(), 8u);
    const ValidationReport after = Validate(soup);
    EXPECT_TRUE(after.defects.empty()) << after.Summary();
    EXPECT_TRUE(after.closed());
    EXPECT_DOUBLE_EQ(Area(soup), 6.0);
}

TEST(Repair, RemovesNanDuplicateCollapsedAndDegenerateFaces) {
    Mesh m = Cube();
    m.positions.push_back({std::numeric_limits<float>::quiet_NaN(), 0, 0});  // 8
    m.triangles.push_back({8, 0, 1});                                        // NaN face
    m.triangles.push_back({0, 1, 77});                                       // out of range
    m.triangles.push_back({4, 6, 5});                                        // duplicate of face 2
    m.triangles.push_back({1, 1, 2});                                        // collapsed
    m.normals.assign(m.positions.size(), Vec3f{0, 0, 1});
    const RepairReport r = Repair(m);
    EXPECT_EQ(r.removed_non_finite_faces, 1u) << r.Summary();
    EXPECT_EQ(r.removed_out_of_range_faces, 1u);
    EXPECT_EQ(r.removed_duplicate_faces, 1u);
    EXPECT_EQ(r.removed_collapsed_faces, 1u);
    EXPECT_EQ(r.removed_unreferenced_vertices, 1u);  // the NaN vertex
    EXPECT_TRUE(r.normals_dropped);
    EXPECT_TRUE(m.normals.empty());
    const ValidationReport v = Validate(m);
    EXPECT_TRUE(v.defects.empty()) << v.Summary();
    EXPECT_EQ(m.triangles.size(), 12u);
}

TEST(Repair, LeavesACleanMeshExactlyAsItWas) {
    Mesh m = AwkwardCube();
    const Mesh before = m;
    const RepairReport r = Repair(m);
    EXPECT_FALSE(r.changed()) << r.Summary();
    EXPECT_EQ(r.Summary(), "nothing to repair");
    ExpectSameMesh(before, m, true);
}

// ---------------------------------------------------------------------------
// Errors name the file

TEST_F(IoTest, MissingEmptyAndDirectoryFiles) {
    EXPECT_THROW(ReadMesh(Path("missing.ply")), IoError);
    ExpectError(Path("missing.ply"), {"cannot open"});
    const std::string empty = WriteText("empty.obj", "");
    EXPECT_THROW(ReadMesh(empty), DataError);
    ExpectError(empty, {"empty"});
    fs::create_directories(Path("folder.off"));
    EXPECT_THROW(ReadMesh(Path("folder.off")), IoError);
    const std::string points = WriteText("points.obj", "v 0 0 0\nv 1 0 0\n");
    ExpectError(points, {"no faces"});
}

TEST_F(IoTest, MalformedTextNamesTheLine) {
    ExpectError(WriteText("bad_v.obj", "v 0 0 0\nv 1 zero 0\n"), {":2:", "three numbers"});
    ExpectError(WriteText("bad_f.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\n\nf 1 2 4\n"),
                {":5:", "out of range"});
    ExpectError(WriteText("zero.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 0 1 2\n"), {":4:"});
    ExpectError(WriteText("two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n"), {"line 3", "at least 3"});
    ExpectError(WriteText("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n1 1 0\n3 0 1 3\n"),
                {"line 6", "out of range"});
    ExpectError(WriteText("short.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n"), {"truncated", "2 of 3"});
    ExpectError(WriteText("noheader.off", "3 1 0\n"), {":1:", "OFF header"});
    ExpectError(WriteText("bin.off", "OFF BINARY\n"), {"binary OFF"});
    ExpectError(WriteText("bad.ply",
                          "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                          "property float y\nproperty float z\nend_header\n0 0 zz\n"),
                {":8:", "'zz'"});
    ExpectError(WriteText("nohdr.ply", "ply\nformat ascii 1.0\n"), {"end_header"});
    ExpectError(WriteText("notply.ply", "solid x\n"), {"not a PLY"});
    ExpectError(WriteText("bad.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n"),
                {":4:", "three numbers"});
    ExpectError(WriteText("junk.stl", "hello"), {"not an STL"});
}

TEST_F(IoTest, TruncatedBinaryFilesNameTheElement) {
    const std::string ply = Path("cut.ply");
    WriteMesh(ply, Cube());
    fs::resize_file(ply, fs::file_size(ply) - 20);
    ExpectError(ply, {"truncated", "face 10"});
    const std::string stl = Path("cut.stl");
    WriteMesh(stl, Cube());
    fs::resize_file(stl, fs::file_size(stl) - 20);
    ExpectError(stl, {"truncated", "12 triangles"});
}

// ---------------------------------------------------------------------------
// Atomic writes

TEST_F(IoTest, FailedWriteLeavesTheExistingFileIntact) {
    const std::string path = WriteText("keep.ply", "precious");
    // A write that fails half-way: the file size limit is hit while writing.
    Mesh big;
    for (std::uint32_t i = 0; i < 20000; ++i) {
        big.positions.push_back({static_cast<float>(i), 0, 0});
        big.positions.push_back({static_cast<float>(i), 1, 0});
        big.positions.push_back({static_cast<float>(i) + 1, 0, 0});
        big.triangles.push_back({3 * i, 3 * i + 2, 3 * i + 1});
    }
    rlimit old{};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
    auto* old_handler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limited = old;
    limited.rlim_cur = 64 * 1024;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limited), 0);
    bool threw_io = false;
    try {
        WriteMesh(path, big);
    } catch (const IoError& e) {
        threw_io = true;
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, old_handler);
    EXPECT_TRUE(threw_io);
    std::ifstream in(path);
    std::string content;
    std::getline(in, content);
    EXPECT_EQ(content, "precious");
    EXPECT_EQ(Files(), std::vector<std::string>{"keep.ply"});  // no temporary left

    // Invalid meshes are refused before anything is written.
    Mesh broken = Cube();
    broken.triangles[0][0] = 99;
    EXPECT_THROW(WriteMesh(path, broken), InvalidArgument);
    EXPECT_EQ(Files(), std::vector<std::string>{"keep.ply"});
    // A missing folder is an IoError naming the path.
    EXPECT_THROW(WriteMesh(Path("nowhere/x.ply"), Cube()), IoError);
    // And a successful write replaces it.
    WriteMesh(path, Cube());
    EXPECT_EQ(ReadMesh(path).triangles.size(), 12u);
}

// ---------------------------------------------------------------------------
// Optional: CGAL's demo meshes (scripts/fetch_test_meshes.sh), skipped when absent.

TEST_F(IoTest, CgalDemoMeshesIfPresent) {
    // MICROSCATTER_TEST_MESHES: a folder holding CGAL's data/meshes, e.g. from
    //   apt-get download libcgal-demo && dpkg -x libcgal-demo_*.deb x &&
    //   tar xzf x/usr/share/doc/libcgal-dev/data.tar.gz data/meshes
    const char* env = std::getenv("MICROSCATTER_TEST_MESHES");
    if (env == nullptr) GTEST_SKIP() << "MICROSCATTER_TEST_MESHES not set (CGAL demo meshes)";
    const fs::path bunny = fs::path(env) / "bunny00.off";
    if (!fs::exists(bunny)) GTEST_SKIP() << "no " << bunny;
    ReadReport report;
    const Mesh m = ReadMesh(bunny.string(), {}, &report);
    EXPECT_GT(m.triangles.size(), 70000u);
    EXPECT_FALSE(report.validation.has_errors()) << report.validation.Summary();
    const std::string out = Path("bunny.ply");
    WriteMesh(out, m);
    ExpectSameMesh(m, ReadMesh(out), false);
}

}  // namespace
}  // namespace microscatter::microgeom
