// `xsect reconstruct --dump-stages`: one VTP per stage with its arrays; the diagram cells
// tile the box, the label cells agree with the reconstruction (docs/output.md, algorithm.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "common/point_in_surface.h"
#include "common/run_cli.h"
#include "xsect/io/mesh_io.h"

namespace fs = std::filesystem;
using namespace xsect;
using test::run_cli;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

const fs::path kExample = fs::path(XSECT_TESTDATA) / "sections" / "stages_example.json";

/// Per cell id: volume (divergence theorem over the fan-triangulated outward faces) and
/// vertex centroid. Display doubles: the checks below are relative.
struct CellGeometry {
  double volume = 0;
  Point3 centroid{0, 0, 0};
  std::int32_t label = -1;
};

std::map<std::int32_t, CellGeometry> cells_of(const meshing::PolygonSoup& s) {
  std::map<std::int32_t, CellGeometry> out;
  std::map<std::int32_t, std::set<std::int32_t>> verts;
  const auto& cell = *s.cell_array("cell");
  const auto* label = s.cell_array("label");
  for (std::size_t i = 0; i < s.polygons.size(); ++i) {
    const auto& p = s.polygons[i];
    CellGeometry& g = out[cell[i]];
    if (label) g.label = (*label)[i];
    for (std::size_t k = 1; k + 1 < p.size(); ++k)
      g.volume += dot(s.vertices[p[0]], cross(s.vertices[p[k]], s.vertices[p[k + 1]])) / 6.0;
    verts[cell[i]].insert(p.begin(), p.end());
  }
  for (auto& [id, g] : out) {
    for (std::int32_t v : verts[id]) g.centroid = g.centroid + s.vertices[v];
    g.centroid = (1.0 / double(verts[id].size())) * g.centroid;
  }
  return out;
}

double polygon_area(const meshing::PolygonSoup& s, const std::vector<std::int32_t>& p) {
  Point3 n{0, 0, 0};
  for (std::size_t k = 1; k + 1 < p.size(); ++k)
    n = n + cross(s.vertices[p[k]] - s.vertices[p[0]], s.vertices[p[k + 1]] - s.vertices[p[0]]);
  return 0.5 * norm(n);
}

}  // namespace

TEST(StagesCli, DumpsEveryStageWithItsArraysAndCellsThatTileTheBox) {
  const fs::path dir = test::fresh_dir("stages_dump");
  // --fair none: the label cells below are compared with the written surfaces, which must be
  // the exact partition's (the default light fairing moves them, docs/fairing.md).
  auto r = run_cli("-q reconstruct " + q(kExample) + " -o " + q(dir / "rec") +
                   " --fair none --format vtp --dump-stages " + q(dir / "rec" / "stages"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("validate " + q(dir / "rec") + " --sections " + q(kExample));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;

  const auto rep = nlohmann::json::parse(test::slurp(dir / "rec" / "report.json"));
  ASSERT_EQ(rep.at("stage_files").size(), 4u);
  const double t = rep.at("stage_front_time_mm").get<double>();
  EXPECT_NEAR(t, 0.4 * rep.at("box").at("spacing_mm").get<double>(), 1e-12);
  const auto lo = rep.at("box").at("min").get<std::vector<double>>();
  const auto hi = rep.at("box").at("max").get<std::vector<double>>();
  const double box_volume = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);

  const fs::path st = dir / "rec" / "stages";
  auto has = [](const meshing::PolygonSoup& s, std::initializer_list<const char*> names) {
    for (const char* n : names) {
      const auto* a = s.cell_array(n);
      if (!a || a->size() != s.polygons.size()) return ::testing::AssertionFailure() << "array " << n;
    }
    return s.polygons.empty() ? ::testing::AssertionFailure() << "no polygons"
                              : ::testing::AssertionSuccess();
  };

  // Fronts at time t: the full section "bottom" (z = 0, index 0) sends the planes z = ±t.
  const meshing::PolygonSoup fronts = io::read_polygon_soup_vtp((st / "stage_fronts.vtp").string());
  ASSERT_TRUE(has(fronts, {"owner", "piece"}));
  const auto* time = fronts.point_array("arrival_time");
  ASSERT_TRUE(time && time->size() == fronts.vertices.size());
  std::set<std::int32_t> front_owners;
  for (std::size_t i = 0; i < fronts.polygons.size(); ++i) {
    const std::int32_t o = (*fronts.cell_array("owner"))[i];
    front_owners.insert(o);
    if (o == 0) {
      for (std::int32_t v : fronts.polygons[i]) EXPECT_NEAR(std::abs(fronts.vertices[v].z), t, 1e-9);
    }
  }
  EXPECT_EQ(front_owners, (std::set<std::int32_t>{0, 1, 2}));  // box-face fronts left out
  for (double x : *time) EXPECT_EQ(x, t);

  // Diagram cells: as many as the report says, positive volumes summing to the box.
  const meshing::PolygonSoup diagram =
      io::read_polygon_soup_vtp((st / "stage_diagram_cells.vtp").string());
  ASSERT_TRUE(has(diagram, {"cell", "owner", "piece"}));
  const auto dcells = cells_of(diagram);
  EXPECT_EQ(dcells.size(), rep.at("table1").at("arrangement_cells").get<std::size_t>());
  double sum = 0;
  for (const auto& [id, g] : dcells) {
    EXPECT_GT(g.volume, 0) << "cell " << id;
    sum += g.volume;
  }
  EXPECT_NEAR(sum / box_volume, 1.0, 1e-9);

  // Label cells: tile the box too; each one's label is the reconstruction's label at its
  // centroid (inside exactly the surface of its label, none for label 0), and per label the
  // cell volumes add up to the label's volume in report.json.
  const meshing::PolygonSoup labelled =
      io::read_polygon_soup_vtp((st / "stage_label_cells.vtp").string());
  ASSERT_TRUE(has(labelled, {"cell", "owner", "piece", "label"}));
  const auto lcells = cells_of(labelled);
  EXPECT_EQ(lcells.size(), rep.at("table1").at("label_cells").get<std::size_t>());
  std::map<std::int32_t, meshing::LabelSurface> surfaces;
  std::map<std::int32_t, double> reported;
  for (const auto& l : rep.at("labels")) {
    const auto id = l.at("id").get<std::int32_t>();
    surfaces[id] = io::read_label_surface((dir / "rec" / ("label_" + std::to_string(id) + ".vtp")).string());
    reported[id] = l.at("volume_mm3").get<double>();
  }
  ASSERT_EQ(surfaces.size(), 2u);
  std::map<std::int32_t, double> by_label;
  sum = 0;
  for (const auto& [id, g] : lcells) {
    sum += g.volume;
    by_label[g.label] += g.volume;
    for (const auto& [l, surf] : surfaces)
      EXPECT_EQ(test::is_inside(surf, g.centroid), l == g.label)
          << "label cell " << id << " (label " << g.label << ") vs surface of label " << l;
  }
  EXPECT_NEAR(sum / box_volume, 1.0, 1e-9);
  for (const auto& [l, v] : reported) EXPECT_NEAR(by_label[l] / v, 1.0, 1e-9) << "label " << l;

  // Interface regions: different labels on the two sides; together exactly the area of the
  // conforming interface mesh.
  const meshing::PolygonSoup regions =
      io::read_polygon_soup_vtp((st / "stage_interface_regions.vtp").string());
  ASSERT_TRUE(has(regions, {"region", "label_front", "label_back", "owner"}));
  double region_area = 0;
  for (std::size_t i = 0; i < regions.polygons.size(); ++i) {
    EXPECT_NE((*regions.cell_array("label_front"))[i], (*regions.cell_array("label_back"))[i]);
    region_area += polygon_area(regions, regions.polygons[i]);
  }
  const meshing::InterfaceMesh mesh = io::read_interface_vtp((dir / "rec" / "interfaces.vtp").string());
  double mesh_area = 0;
  for (const auto& tri : mesh.triangles)
    mesh_area += 0.5 * norm(cross(mesh.vertices[tri[1]] - mesh.vertices[tri[0]],
                                  mesh.vertices[tri[2]] - mesh.vertices[tri[0]]));
  EXPECT_NEAR(region_area / mesh_area, 1.0, 1e-9);
  fs::remove_all(dir);
}

TEST(StagesCli, WritesNoStagesUnlessAskedAndHonoursTheFrontTime) {
  const fs::path dir = test::fresh_dir("stages_off");
  // --fair none in both runs: the comparison below is about the exact partition.
  auto r = run_cli("-q reconstruct " + q(kExample) + " -o " + q(dir / "plain") + " --fair none");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("validate " + q(dir / "plain") + " --sections " + q(kExample));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  auto rep = nlohmann::json::parse(test::slurp(dir / "plain" / "report.json"));
  EXPECT_FALSE(rep.contains("stage_files"));

  r = run_cli("-q reconstruct " + q(kExample) + " -o " + q(dir / "rec") + " --fair none --dump-stages " +
              q(dir / "st") + " --dump-front-time 2.5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("validate " + q(dir / "rec") + " --sections " + q(kExample));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  rep = nlohmann::json::parse(test::slurp(dir / "rec" / "report.json"));
  EXPECT_EQ(rep.at("stage_front_time_mm").get<double>(), 2.5);
  const meshing::PolygonSoup fronts = io::read_polygon_soup_vtp((dir / "st" / "stage_fronts.vtp").string());
  for (std::size_t i = 0; i < fronts.polygons.size(); ++i) {
    if ((*fronts.cell_array("owner"))[i] == 1) {  // "top", the full plane z = 12
      for (std::int32_t v : fronts.polygons[i]) EXPECT_NEAR(std::abs(fronts.vertices[v].z - 12), 2.5, 1e-9);
    }
  }
  // The same decomposition and the same triangles with and without the dump: the dump's
  // exact work tightens the interval approximations that the label-cell candidate filter
  // reads, but the split is decided exactly (docs/core.md, determinism). Before, a
  // redundant same-label split differed (label_cells 574 vs 575 here) and so did the
  // triangles. Compared as sets of triangles (exact doubles, labels, orientation), and as
  // bytes: the triangle order no longer depends on the process (docs/core.md, determinism).
  const auto plain = nlohmann::json::parse(test::slurp(dir / "plain" / "report.json"));
  for (const char* k : {"arrangement_cells", "label_cells", "output_triangles", "output_vertices", "overlays", "pieces"})
    EXPECT_EQ(rep["table1"][k], plain["table1"][k]) << k;
  auto triangle_set = [](const fs::path& vtp) {
    const meshing::InterfaceMesh m = io::read_interface_vtp(vtp.string());
    std::set<std::vector<double>> out;
    for (std::size_t i = 0; i < m.triangles.size(); ++i) {
      std::vector<std::vector<double>> c;
      for (int k = 0; k < 3; ++k) {
        const Point3& p = m.vertices[std::size_t(m.triangles[i][std::size_t(k)])];
        c.push_back({p.x, p.y, p.z});
      }
      std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());  // keeps orientation
      std::vector<double> key{double(m.label_front[i]), double(m.label_back[i])};
      for (const auto& q : c) key.insert(key.end(), q.begin(), q.end());
      out.insert(key);
    }
    return out;
  };
  const auto tri_rec = triangle_set(dir / "rec" / "interfaces.vtp");
  EXPECT_EQ(tri_rec.size(), rep["table1"]["output_triangles"].get<std::size_t>());
  EXPECT_TRUE(tri_rec == triangle_set(dir / "plain" / "interfaces.vtp"));
  EXPECT_TRUE(test::slurp(dir / "rec" / "interfaces.vtp") == test::slurp(dir / "plain" / "interfaces.vtp"));
  ASSERT_EQ(rep["labels"].size(), plain["labels"].size());
  for (std::size_t i = 0; i < rep["labels"].size(); ++i)
    for (const char* k : {"volume_mm3", "area_mm2"}) {
      const double a = rep["labels"][i][k].get<double>(), b = plain["labels"][i][k].get<double>();
      EXPECT_NEAR(a, b, 1e-9 * std::abs(b)) << k << " of label " << rep["labels"][i]["id"];
    }
  fs::remove_all(dir);
}
