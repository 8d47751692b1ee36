#pragma once
/// Private to xsect::eval: the pieces of output validation, one file each.
///  - validate_topology.cpp: closed / oriented edge counts (combinatorial, on vertex
///    indices; no geometry).
///  - validate_interpolation.cpp: input contour edges covered by mesh edges (doubles with
///    the documented tolerance, docs/output.md).
///  - validate_output.cpp: exact geometry (CGAL Epeck): degenerate triangles, intersecting
///    triangle pairs, volume sign, the winding rule (nesting within a label, overlap between
///    labels; meshing::winding_in_front); and the public entry points.
#include <string>
#include <vector>

#include "xsect/eval/validate_output.h"

namespace xsect::eval::detail {

/// Appends issues, keeping at most `max_per_key` detailed issues per (check, where-prefix)
/// and one "... and N more" issue after flush().
class IssueSink {
 public:
  explicit IssueSink(std::vector<ValidationIssue>& out, std::size_t max_per_key = 10)
      : out_(out), max_(max_per_key) {}
  ~IssueSink() { flush(); }
  void add(const std::string& check, const std::string& key, const std::string& where,
           const std::string& message);
  void flush();

 private:
  struct Count {
    std::string check, key;
    std::size_t n = 0;
  };
  std::vector<ValidationIssue>& out_;
  std::size_t max_;
  std::vector<Count> counts_;
};

/// Closedness and orientation of one surface (STYLE: decision documented in
/// docs/output.md): for every undirected edge {a, b}, #(a->b) must equal #(b->a). An odd
/// total count is a boundary ("closed"); an even total with #(a->b) != #(b->a) is an
/// orientation flip ("oriented"). Edges used 4, 6, ... times with balanced directions
/// (a label touching itself along an edge) are accepted. Returns true when both hold.
/// O(T log T).
bool check_closed_oriented(const meshing::LabelSurface& s, const std::string& where,
                           IssueSink& sink);

/// Every input contour edge between two different labels inside its section's known
/// region is covered by mesh edges (DESIGN.md §1 (1)). O(E·deg) after an O(V) hash.
void check_interpolation(const meshing::InterfaceMesh& m, const sections::SectionSet& secs,
                         IssueSink& sink);

}  // namespace xsect::eval::detail
