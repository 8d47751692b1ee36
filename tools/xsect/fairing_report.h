#pragma once
// Shared by `xsect fair` and `xsect reconstruct --fair`: the fairing options on the command
// line and the fairing record (options, vertex classes, moves, guard, roughness, mesh
// quality and per-label volume/area before and after) written to fairing.json / report.json.
// Defined in cmd_fair.cpp.
#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>
#include <string>

#include "xsect/fairing/fair.h"
#include "xsect/meshing/interface_mesh.h"

namespace xsect::cli {

/// Adds --fair LEVEL (bound to `level`, default shown), --fair-iterations N,
/// --fair-max-move F, --fair-curvature F, --fair-cap F, --fair-toward B and --fair-volume B
/// to `c`.
void add_fair_options(CLI::App* c, std::string& level, fairing::FairOptions& opt);

/// The fairing record of `r` = fair_interface_mesh(before, ..., opt).
nlohmann::json fairing_json(const meshing::InterfaceMesh& before, const fairing::FairingResult& r,
                            const fairing::FairOptions& opt);

/// One line for stderr: level, moves, roughness, min-angle median before -> after.
std::string fairing_summary(const fairing::FairingStats& st);

/// "xsect: warning: ..." on stderr when fairing returned its input (winding_rule_fallback).
void warn_if_fell_back(const fairing::FairingStats& st);

}  // namespace xsect::cli
