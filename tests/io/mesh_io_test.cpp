// tests for xsect/io/mesh_io.h
#include "xsect/io/mesh_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "io/test_meshes.h"
#include "xsect/common/errors.h"

namespace fs = std::filesystem;
using namespace xsect;
using namespace xsect::io;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("xsect_io_test_" + name + "_" +
                                                 std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_text(const fs::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}

/// A surface with non-representable-in-float coordinates (to test double round trips).
meshing::LabelSurface irregular_surface() {
  meshing::InterfaceMesh m = testmesh::two_cubes_sharing_a_face();
  for (auto& v : m.vertices) v = v + Point3{0.1, 1.0 / 3.0, -1e-7};
  return meshing::extract_label_surface(m, 2);
}

std::string expect_input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

}  // namespace

TEST(ParseMeshFormats, AcceptsListsAndRejectsUnknownOrEmpty) {
  EXPECT_EQ(parse_mesh_formats("stl,ply"), (std::vector<MeshFormat>{MeshFormat::stl, MeshFormat::ply}));
  EXPECT_EQ(parse_mesh_formats(" VTP , obj,vtp"), (std::vector<MeshFormat>{MeshFormat::vtp, MeshFormat::obj}));
  EXPECT_EQ(extension(MeshFormat::obj), "obj");
  EXPECT_THROW(parse_mesh_formats("stl,off"), InputError);
  EXPECT_THROW(parse_mesh_formats(" , "), InputError);
}

TEST(InterfaceVtp, RoundTripKeepsVerticesTrianglesLabelsAndOwnerExactly) {
  const fs::path d = fresh_dir("ivtp");
  meshing::InterfaceMesh m = testmesh::cube_with_cavity();
  m.vertices[3] = m.vertices[3] + Point3{1.0 / 3.0, 1e-300, -0.1};
  for (std::size_t i = 0; i < m.owner.size(); ++i) m.owner[i] = static_cast<int>(i % 7) - 6;
  write_interface_vtp(m, (d / "interfaces.vtp").string());
  const meshing::InterfaceMesh r = read_interface_vtp((d / "interfaces.vtp").string());
  EXPECT_EQ(r.vertices, m.vertices);
  EXPECT_EQ(r.triangles, m.triangles);
  EXPECT_EQ(r.label_front, m.label_front);
  EXPECT_EQ(r.label_back, m.label_back);
  EXPECT_EQ(r.owner, m.owner);
  // The file is binary appended with int32 label arrays and double points.
  std::ifstream in(d / "interfaces.vtp", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("format=\"appended\""), std::string::npos);
  EXPECT_NE(text.find("encoding=\"raw\""), std::string::npos);
  EXPECT_NE(text.find("type=\"Int32\" Name=\"label_front\""), std::string::npos);
  EXPECT_NE(text.find("type=\"Float64\""), std::string::npos);
}

TEST(InterfaceVtp, OmitsOwnerWhenUnknown) {
  const fs::path d = fresh_dir("ivtp_noowner");
  meshing::InterfaceMesh m = testmesh::unit_cube();
  m.owner.clear();
  write_interface_vtp(m, (d / "i.vtp").string());
  EXPECT_TRUE(read_interface_vtp((d / "i.vtp").string()).owner.empty());
}

TEST(InterfaceVtp, RejectsMissingFileNonVtpAndMissingLabelArraysNamingTheFile) {
  const fs::path d = fresh_dir("ivtp_bad");
  std::string msg = expect_input_error([&] { read_interface_vtp((d / "none.vtp").string()); });
  EXPECT_NE(msg.find("none.vtp"), std::string::npos);
  EXPECT_NE(msg.find("no such file"), std::string::npos);

  write_text(d / "text.vtp", "hello, not xml\n");
  msg = expect_input_error([&] { read_interface_vtp((d / "text.vtp").string()); });
  EXPECT_NE(msg.find("text.vtp"), std::string::npos);

  // A label surface .vtp has no label_front/label_back arrays.
  write_label_surface(meshing::extract_label_surface(testmesh::unit_cube(), 1), MeshFormat::vtp,
                      (d / "label_1.vtp").string());
  msg = expect_input_error([&] { read_interface_vtp((d / "label_1.vtp").string()); });
  EXPECT_NE(msg.find("label_front"), std::string::npos);
  EXPECT_NE(msg.find("label_1.vtp"), std::string::npos);
}

TEST(InterfaceVtp, RejectsNonFinitePoints) {
  const fs::path d = fresh_dir("ivtp_nan");
  meshing::InterfaceMesh m = testmesh::unit_cube();
  write_interface_vtp(m, (d / "ok.vtp").string());
  EXPECT_NO_THROW(read_interface_vtp((d / "ok.vtp").string()));
  m.vertices[2].y = std::numeric_limits<double>::quiet_NaN();
  write_interface_vtp(m, (d / "nan.vtp").string());
  const std::string msg = expect_input_error([&] { read_interface_vtp((d / "nan.vtp").string()); });
  EXPECT_NE(msg.find("points[2]"), std::string::npos);
}

class SurfaceRoundTrip : public ::testing::TestWithParam<MeshFormat> {};

TEST_P(SurfaceRoundTrip, WriteThenReadGivesTheSameMesh) {
  const MeshFormat f = GetParam();
  const fs::path d = fresh_dir("rt_" + extension(f));
  const meshing::LabelSurface s = irregular_surface();
  const std::string p = (d / ("label_2." + extension(f))).string();
  write_label_surface(s, f, p, {1.0, 0.5, 0.0});
  const meshing::LabelSurface r = read_label_surface(p);
  ASSERT_EQ(r.vertices.size(), s.vertices.size());
  ASSERT_EQ(r.triangles.size(), s.triangles.size());
  if (f == MeshFormat::stl) {
    // STL stores float32 corners; the reader welds them back into shared vertices. Vertex
    // order is first use, which is the order extract_label_surface produced too.
    for (std::size_t i = 0; i < s.vertices.size(); ++i) {
      EXPECT_EQ(r.vertices[i].x, static_cast<double>(static_cast<float>(s.vertices[i].x)));
      EXPECT_EQ(r.vertices[i].y, static_cast<double>(static_cast<float>(s.vertices[i].y)));
      EXPECT_EQ(r.vertices[i].z, static_cast<double>(static_cast<float>(s.vertices[i].z)));
    }
  } else {
    EXPECT_EQ(r.vertices, s.vertices);
  }
  EXPECT_EQ(r.triangles, s.triangles);
  if (f == MeshFormat::ply || f == MeshFormat::vtp || f == MeshFormat::obj) {
    EXPECT_EQ(r.label, 2);
  }
}

INSTANTIATE_TEST_SUITE_P(AllFormats, SurfaceRoundTrip,
                         ::testing::Values(MeshFormat::stl, MeshFormat::ply, MeshFormat::obj,
                                           MeshFormat::vtp),
                         [](const auto& info) { return extension(info.param); });

TEST(ReadLabelSurface, StlReaderWeldsEqualCornersSoEveryEdgeIsShared) {
  const fs::path d = fresh_dir("stl_weld");
  const meshing::LabelSurface s = meshing::extract_label_surface(testmesh::unit_cube(), 1);
  write_label_surface(s, MeshFormat::stl, (d / "c.stl").string());
  EXPECT_EQ(fs::file_size(d / "c.stl"), 84u + 50u * 12u);
  const meshing::LabelSurface r = read_label_surface((d / "c.stl").string());
  EXPECT_EQ(r.vertices.size(), 8u);
  EXPECT_EQ(r.triangles.size(), 12u);
}

TEST(ReadLabelSurface, ReadsAsciiStlAndAsciiPly) {
  const fs::path d = fresh_dir("ascii");
  write_text(d / "t.stl",
             "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
             "   vertex 0 1 0\n  endloop\n endfacet\n facet normal 0 0 1\n  outer loop\n"
             "   vertex 1 0 0\n   vertex 1 1 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n");
  const meshing::LabelSurface a = read_label_surface((d / "t.stl").string());
  EXPECT_EQ(a.vertices.size(), 4u);
  EXPECT_EQ(a.triangles.size(), 2u);
  write_text(d / "t.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar int vertex_index\n"
             "property int label\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 7\n");
  const meshing::LabelSurface b = read_label_surface((d / "t.ply").string());
  EXPECT_EQ(b.triangles.size(), 1u);
  EXPECT_EQ(b.label, 7);
}

TEST(ReadLabelSurface, ReadsOffWithCommentsAndFaceColoursAndRejectsItsDefects) {
  // The shared real meshes (CGAL's femur, knot, eight; the bunny) are OFF files.
  const fs::path d = fresh_dir("off");
  write_text(d / "t.off",
             "OFF # tetrahedron\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n# faces\n"
             "3 0 2 1\n3 0 1 3 255 0 0\n3 0 3 2\n3 1 2 3\n");
  const meshing::LabelSurface a = read_label_surface((d / "t.off").string());
  ASSERT_EQ(a.vertices.size(), 4u);
  ASSERT_EQ(a.triangles.size(), 4u);
  EXPECT_EQ(a.vertices[3].z, 1.0);
  EXPECT_EQ(a.triangles[1], (std::array<std::int32_t, 3>{0, 1, 3}));
  const auto error_of = [&](const std::string& name, const std::string& text) {
    write_text(d / name, text);
    return expect_input_error([&] { read_label_surface((d / name).string()); });
  };
  std::string msg = error_of("q.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  EXPECT_NE(msg.find("q.off"), std::string::npos);
  EXPECT_NE(msg.find("line 7"), std::string::npos);
  EXPECT_NE(msg.find("non-triangle"), std::string::npos);
  msg = error_of("i.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  EXPECT_NE(msg.find("vertex index 3 out of range (3 vertices)"), std::string::npos);
  msg = error_of("s.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n");
  EXPECT_NE(msg.find("truncated"), std::string::npos);
  msg = error_of("c.off", "COFF\n3 1 0\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n0 1 0 1 1 1 1\n3 0 1 2\n");
  EXPECT_NE(msg.find("OFF variant 'COFF'"), std::string::npos);
  msg = error_of("n.off", "OFF\n3 1 0\n0 nan 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NE(msg.find("non-finite"), std::string::npos);
  msg = error_of("x.off", "OFF\n3 1 0\n0 0,5 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NE(msg.find("line 3"), std::string::npos);
  msg = error_of("e.off", "");
  EXPECT_NE(msg.find("empty file"), std::string::npos);
}

TEST(ReadLabelSurface, RejectsNonTriangleFacesInEachFormat) {
  const fs::path d = fresh_dir("quads");
  write_text(d / "q.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_NO_THROW(read_label_surface((d / "q.obj").string()));
  write_text(d / "q.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  std::string msg = expect_input_error([&] { read_label_surface((d / "q.obj").string()); });
  EXPECT_NE(msg.find("q.obj"), std::string::npos);
  EXPECT_NE(msg.find("non-triangle"), std::string::npos);
  write_text(d / "q.ply",
             "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n"
             "property double z\nelement face 1\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  msg = expect_input_error([&] { read_label_surface((d / "q.ply").string()); });
  EXPECT_NE(msg.find("non-triangle"), std::string::npos);
  write_text(d / "q.vtp",
             "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\">\n<PolyData>\n"
             "<Piece NumberOfPoints=\"4\" NumberOfPolys=\"1\">\n<Points>\n"
             "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
             "0 0 0 1 0 0 1 1 0 0 1 0</DataArray>\n</Points>\n<Polys>\n"
             "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">0 1 2 3</DataArray>\n"
             "<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">4</DataArray>\n"
             "</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n");
  msg = expect_input_error([&] { read_label_surface((d / "q.vtp").string()); });
  EXPECT_NE(msg.find("non-triangle"), std::string::npos);
  EXPECT_NE(msg.find("q.vtp"), std::string::npos);
}

TEST(ReadLabelSurface, RejectsBadIndicesGarbageAndUnknownExtensions) {
  const fs::path d = fresh_dir("garbage");
  write_text(d / "i.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
  EXPECT_NE(expect_input_error([&] { read_label_surface((d / "i.obj").string()); }).find("line 3"),
            std::string::npos);
  write_text(d / "n.obj", "v 0 nan 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_NE(expect_input_error([&] { read_label_surface((d / "n.obj").string()); }).find("non-finite"),
            std::string::npos);
  write_text(d / "g.stl", "garbage");
  EXPECT_THROW(read_label_surface((d / "g.stl").string()), InputError);
  write_text(d / "g.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
                          "property double x\nproperty double y\nproperty double z\nend_header\n"
                          "short");
  EXPECT_NE(expect_input_error([&] { read_label_surface((d / "g.ply").string()); }).find("truncated"),
            std::string::npos);
  write_text(d / "m.xyz", "OFF\n");
  EXPECT_NE(expect_input_error([&] { read_label_surface((d / "m.xyz").string()); })
                .find("unknown surface file extension '.xyz'"),
            std::string::npos);
  EXPECT_THROW(read_label_surface((d / "missing.stl").string()), InputError);
}

TEST(WriteOutputMeshes, CreatesTheFolderWritesEveryLabelAndFormatAndRemovesStaleFiles) {
  const fs::path d = fresh_dir("out") / "nested" / "out";
  fs::create_directories(d);
  write_text(d / "label_9.stl", "stale");
  write_text(d / "notes.txt", "keep me");
  const meshing::InterfaceMesh m = testmesh::two_cubes_sharing_a_face();
  const std::vector<sections::LabelInfo> labels = {{1, "a", {1, 0, 0}}, {2, "b", {0, 0, 1}}};
  const auto written = write_output_meshes(m, d.string(), {MeshFormat::stl, MeshFormat::ply}, labels);
  EXPECT_EQ(written.size(), 5u);
  for (const char* n : {"interfaces.vtp", "label_1.stl", "label_1.ply", "label_2.stl", "label_2.ply"})
    EXPECT_TRUE(fs::exists(d / n)) << n;
  EXPECT_FALSE(fs::exists(d / "label_9.stl"));
  EXPECT_TRUE(fs::exists(d / "notes.txt"));
  EXPECT_EQ(read_label_surface((d / "label_1.ply").string()).triangles.size(), 12u);
  EXPECT_EQ(read_interface_vtp((d / "interfaces.vtp").string()).triangles.size(), 22u);
  // PLY carries the label's colour per face.
  std::ifstream in(d / "label_2.ply", std::ios::binary);
  const std::string ply((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(ply.find("property uchar red"), std::string::npos);
  EXPECT_NE(ply.find(std::string("\x00\x00\xff", 3)), std::string::npos);
}

TEST(PolygonSoupVtp, RoundTripKeepsPolygonsAndArraysExactly) {
  const fs::path d = fresh_dir("soup");
  meshing::PolygonSoup s;
  s.vertices = {{0, 0, 0}, {1.0 / 3.0, 0, 0}, {1, 1, 0}, {0, 1, 1e-300}, {0.1, 0.2, 0.3}};
  s.polygons = {{0, 1, 2, 3}, {0, 1, 4}};  // a quad and a triangle
  s.add_cell_array("cell") = {7, -6};
  s.add_cell_array("label") = {0, 2};
  s.add_point_array("arrival_time") = {0, 0.5, 1, 1.5, 2.0 / 3.0};
  write_polygon_soup_vtp(s, (d / "s.vtp").string());
  const meshing::PolygonSoup r = read_polygon_soup_vtp((d / "s.vtp").string());
  EXPECT_EQ(r.vertices, s.vertices);
  EXPECT_EQ(r.polygons, s.polygons);
  ASSERT_NE(r.cell_array("cell"), nullptr);
  EXPECT_EQ(*r.cell_array("cell"), *s.cell_array("cell"));
  ASSERT_NE(r.cell_array("label"), nullptr);
  EXPECT_EQ(*r.cell_array("label"), *s.cell_array("label"));
  ASSERT_NE(r.point_array("arrival_time"), nullptr);
  EXPECT_EQ(*r.point_array("arrival_time"), *s.point_array("arrival_time"));
  EXPECT_EQ(r.cell_array("owner"), nullptr);

  // The interface mesh reader is stricter: a quad is refused, naming the file.
  const std::string msg = expect_input_error([&] { read_interface_vtp((d / "s.vtp").string()); });
  EXPECT_NE(msg.find("s.vtp"), std::string::npos);
  write_text(d / "text.vtp", "hello, not xml\n");
  EXPECT_NE(expect_input_error([&] { read_polygon_soup_vtp((d / "text.vtp").string()); }).find("text.vtp"),
            std::string::npos);
}
