// SPDX-License-Identifier: Apache-2.0
#include "io/particle_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace pdem {

ParticleCsv::ParticleCsv(const std::string& path) : path_(path) {
  std::error_code ec;
  if (const std::filesystem::path dir = std::filesystem::path(path).parent_path(); !dir.empty())
    std::filesystem::create_directories(dir, ec);
  f_ = ec ? nullptr : std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error("cannot write " + path);
  if (std::fputs("t,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz,radius\n", f_) < 0 ||
      std::fflush(f_) != 0)
    throw std::runtime_error("cannot write " + path);
  bytes_ = static_cast<std::uint64_t>(std::ftell(f_));
}

ParticleCsv::ParticleCsv(const std::string& path, std::uint64_t bytes) : path_(path) {
  std::error_code ec;
  const auto have = std::filesystem::file_size(path, ec);
  if (ec || have < bytes)
    throw std::runtime_error(
        fmt::format("cannot resume {}: it holds {} bytes, the checkpoint expects at least {}", path,
                    ec ? 0 : have, bytes));
  std::filesystem::resize_file(path, bytes, ec);
  f_ = ec ? nullptr : std::fopen(path.c_str(), "a");
  if (!f_) throw std::runtime_error("cannot write " + path);
  bytes_ = bytes;
}

ParticleCsv::~ParticleCsv() {
  if (f_) std::fclose(f_);
}

void ParticleCsv::write(const State& s) {
  const Particles& p = s.p;
  // The particles in the domain: a sink's or the domain's removed ones wait in the arrays for
  // the next rebuild, frozen where they left.
  std::vector<std::uint32_t> order;
  order.reserve(p.size());
  for (std::uint32_t i = 0; i < p.size(); ++i)
    if (!(p.flags[i] & k_removed)) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });
  fmt::memory_buffer buf;
  for (auto k : order) {
    const Vec3 &x = p.pos[k], &v = p.vel[k], &w = p.omega[k], &f = p.force[k], &t = p.torque[k];
    fmt::format_to(std::back_inserter(buf),
                   "{:.9g},{},{:.12g},{:.12g},{:.12g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},"
                   "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n",
                   s.time, p.id[k], x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z, f.x, f.y, f.z, t.x,
                   t.y, t.z, p.radius[k]);
  }
  if (std::fwrite(buf.data(), 1, buf.size(), f_) != buf.size() || std::fflush(f_) != 0)
    throw std::runtime_error("cannot write " + path_ + " (disk full?)");
  bytes_ += buf.size();
}

}  // namespace pdem
