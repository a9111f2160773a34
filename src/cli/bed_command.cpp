// SPDX-License-Identifier: Apache-2.0
#include "cli/bed_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <vector>

#include "analysis/bed.hpp"
#include "cli/cli_checks.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_table.hpp"

namespace pdem {
namespace {

namespace fs = std::filesystem;

class Bed final : public BedCommand {
 public:
  explicit Bed(CLI::App& app) {
    cmd_ = app.add_subcommand(
        "bed",
        "a packed bed layer by layer: voidage, pellet size, permeability and pressure drop by "
        "height, from a particle table");
    cmd_->add_option("table", table_, "particle table (CSV with x, y, z, radius; t if several)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd_->add_option("--box", box_, "measuring window xmin,ymin,zmin,xmax,ymax,zmax (m)")
        ->required()
        ->delimiter(',')
        ->expected(6);
    cmd_->add_option("--slab", o_.slab, "layer height (m)")->required()->check(cli::positive);
    cmd_->add_option("--out", out_, "output folder (default: beside the table)");
    cmd_->add_option("--time", time_, "the snapshot nearest this time (s; default the last)");
    cmd_->add_option("--gas-velocity", o_.gas_velocity, "superficial gas velocity (m/s)")
        ->capture_default_str();
    cmd_->add_option("--viscosity", o_.gas_viscosity, "gas viscosity (Pa s)")
        ->capture_default_str()
        ->check(cli::positive);
    cmd_->add_option("--gas-density", o_.gas_density, "gas density (kg/m3)")
        ->capture_default_str()
        ->check(cli::positive);
    cmd_->add_option("--sphericity", o_.sphericity, "particle sphericity (1: spheres)")
        ->capture_default_str()
        ->check(CLI::Range(1e-3, 1.0));
    cmd_->add_option("--tortuosity-exponent", o_.tortuosity_exponent,
                     "zeta in tau = (1/eps)^zeta (Kozeny-Carman)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 5.0));
  }
  bool parsed() const override { return cmd_->parsed(); }

  int run() const override {
    BedOptions o = o_;
    o.box_min = {box_[0], box_[1], box_[2]};
    o.box_max = {box_[3], box_[4], box_[5]};
    if (!(o.box_max.x > o.box_min.x && o.box_max.y > o.box_min.y && o.box_max.z > o.box_min.z)) {
      fmt::print(stderr,
                 "error: --box: each max must exceed its min (xmin,ymin,zmin,xmax,ymax,zmax)\n");
      return 2;
    }
    std::vector<Vec3> centres;
    std::vector<double> radii;
    double snapshot = std::numeric_limits<double>::quiet_NaN();
    const int read = cli::guarded(
        [&] {
          read_table(centres, radii, snapshot);
          return 0;
        },
        true);  // whatever goes wrong in reading the table is a mistake in it
    if (read != 0) return read;
    return cli::guarded([&] { return analyse(centres, radii, snapshot, o); });
  }

 private:
  // The spheres of the table's snapshot nearest --time (the last by default; the whole table
  // when it has no t column).
  void read_table(std::vector<Vec3>& centres, std::vector<double>& radii, double& snapshot) const {
    const CsvTable t(table_);
    const std::size_t cx = t.column("x"), cy = t.column("y"), cz = t.column("z"),
                      cr = t.column("radius");
    if (t.has("t")) {  // several snapshots: the one asked for
      const std::size_t ct = t.column("t");
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < t.rows(); ++i) {
        const double ti = t.number(i, ct);
        const double miss = std::isnan(time_) ? -ti : std::fabs(ti - time_);
        if (miss < best) {
          best = miss;
          snapshot = ti;
        }
      }
    }
    for (std::size_t i = 0; i < t.rows(); ++i) {
      if (!std::isnan(snapshot) && t.number(i, t.column("t")) != snapshot) continue;
      centres.push_back({t.number(i, cx), t.number(i, cy), t.number(i, cz)});
      radii.push_back(t.number(i, cr));
    }
  }

  // The bed of those spheres: bed.json and bed_profile.csv, and the summary printed.
  int analyse(const std::vector<Vec3>& centres, const std::vector<double>& radii, double snapshot,
              const BedOptions& o) const {
    const BedAnalysis bed = analyse_bed(centres, radii, o);
    if (bed.spheres == 0) {
      fmt::print(stderr, "error: {}: no sphere has its centre in the window {}\n", table_,
                 fmt::format("[{}, {}] x [{}, {}] x [{}, {}] m", o.box_min.x, o.box_max.x,
                             o.box_min.y, o.box_max.y, o.box_min.z, o.box_max.z));
      return 2;
    }
    const fs::path out = out_.empty() ? fs::path(table_).parent_path() : fs::path(out_);
    fs::create_directories(out.empty() ? fs::path(".") : out);
    const std::string source =
        std::isnan(snapshot) ? table_ : fmt::format("{} at t = {:.6g} s", table_, snapshot);
    write_file_atomic(out / "bed.json", bed_json(bed, o, source));
    write_file_atomic(out / "bed_profile.csv", bed_profile_csv(bed));
    fmt::print("bed: {} spheres in the window, {} layers of {:.4g} mm ({})\n", bed.spheres,
               bed.layers.size(), 1e3 * o.slab, source);
    fmt::print("  voidage {:.4f}, d32 {:.2f} mm, d50 {:.2f} mm\n", bed.voidage, 1e3 * bed.d32,
               1e3 * bed.d50);
    fmt::print("  segregation index {:.3f}, upper third's mean size / lower third's {:.3f}\n",
               bed.segregation_index, bed.top_bottom_size_ratio);
    fmt::print(
        "  permeability {:.4g} m2 (Kozeny-Carman), pressure drop {:.4g} Pa at {:.3g} m/s "
        "(Ergun, layers in series)\n",
        bed.permeability_m2, bed.pressure_drop_pa, o.gas_velocity);
    fmt::print("  -> {}, {}\n", (out / "bed.json").string(), (out / "bed_profile.csv").string());
    return 0;
  }

  CLI::App* cmd_ = nullptr;
  std::string table_, out_;
  std::vector<double> box_;
  double time_ = std::numeric_limits<double>::quiet_NaN();
  BedOptions o_;
};

}  // namespace

std::unique_ptr<BedCommand> add_bed_command(CLI::App& app) {
  return std::make_unique<Bed>(app);
}

}  // namespace pdem
