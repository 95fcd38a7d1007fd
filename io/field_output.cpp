#include "io/field_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <regex>
#include <stdexcept>
#include <system_error>
#include <variant>

#include "engine/error.hpp"
#include "io/h5.hpp"
#include "engine/shells.hpp"
#include "io/history_csv.hpp"
#include "kernels/tensor.hpp"

namespace blunt {

namespace fs = std::filesystem;

namespace {

constexpr int kSchemaVersion = 1;
// Johnson-Cook state value 0 is the equivalent plastic strain (kernels/materials/johnson_cook.hpp).
constexpr int kJcPlasticStrain = 0;

bool is_plastic(const MaterialParams& m) { return std::holds_alternative<JohnsonCookParams>(m); }

// Extents of one XDMF DataItem, its number type and the HDF5 file:path it points to.
std::string data_item(std::size_t rows, std::size_t cols, const char* number_type, int precision,
                      const std::string& file, const std::string& path) {
  const std::string dims = cols == 0 ? fmt::format("{}", rows) : fmt::format("{} {}", rows, cols);
  return fmt::format(
      "<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" Format=\"HDF\">{}:{}"
      "</DataItem>",
      dims, number_type, precision, file, path);
}

std::string attribute(const char* name, const char* type, const char* center,
                      const std::string& item) {
  return fmt::format(
      "        <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"{}\">\n          {}\n"
      "        </Attribute>\n",
      name, type, center, item);
}

h5::Dataset put(const h5::Group& g, const std::string& name, const std::vector<double>& v,
                std::size_t cols, const char* unit, const h5::WriteOptions& opt) {
  h5::Dataset d =
      cols == 0 ? g.write<double>(name, std::span<const double>(v), opt)
                : g.write<double>(name, std::span<const double>(v), v.size() / cols, cols, opt);
  d.set_attr("unit", unit);
  return d;
}

// The nodes' positions of a frame as an XDMF geometry, and their attributes (the hex and shell
// grids share them).
std::string node_geometry(std::size_t nn, const std::string& frame) {
  return fmt::format("        <Geometry GeometryType=\"XYZ\">\n          {}\n        </Geometry>\n",
                     data_item(nn, 3, "Float", 8, frame, "/nodes/xyz"));
}
std::string node_attributes(std::size_t nn, const std::string& mesh, const std::string& frame) {
  return attribute("node_id", "Scalar", "Node",
                   data_item(nn, 0, "Int", 8, mesh, "/nodes/node_id")) +
         attribute("displacement", "Vector", "Node",
                   data_item(nn, 3, "Float", 8, frame, "/nodes/displacement")) +
         attribute("velocity", "Vector", "Node",
                   data_item(nn, 3, "Float", 8, frame, "/nodes/velocity"));
}

// The XDMF grid of the hex or shell cells (group /NAME of mesh.h5 and the frame): topology,
// the shared node geometry, the cell data and the node data.
std::string cell_grid(const std::string& name, const char* topology, int per_cell, std::size_t ne,
                      std::size_t nn, bool plastic, bool thickness, const std::string& mesh,
                      const std::string& frame) {
  const std::string g = "/" + name + "/";
  std::string s = "      <Grid Name=\"" + name + "\" GridType=\"Uniform\">\n";
  s += fmt::format(
      "        <Topology TopologyType=\"{}\" NumberOfElements=\"{}\" "
      "NodesPerElement=\"{}\">\n          {}\n        </Topology>\n",
      topology, ne, per_cell,
      data_item(ne, static_cast<std::size_t>(per_cell), "Int", 4, mesh, g + "connectivity"));
  s += node_geometry(nn, frame);
  s += attribute("part", "Scalar", "Cell", data_item(ne, 0, "Int", 4, mesh, g + "part"));
  s +=
      attribute("element_id", "Scalar", "Cell", data_item(ne, 0, "Int", 8, mesh, g + "element_id"));
  if (thickness)
    s += attribute("thickness", "Scalar", "Cell",
                   data_item(ne, 0, "Float", 8, mesh, g + "thickness"));
  s += attribute("stress", "Tensor6", "Cell", data_item(ne, 6, "Float", 8, frame, g + "stress"));
  s += attribute("von_mises", "Scalar", "Cell",
                 data_item(ne, 0, "Float", 8, frame, g + "von_mises"));
  if (plastic)
    s += attribute("plastic_strain", "Scalar", "Cell",
                   data_item(ne, 0, "Float", 8, frame, g + "plastic_strain"));
  s += attribute("eroded", "Scalar", "Cell", data_item(ne, 0, "UChar", 1, frame, g + "eroded"));
  s += node_attributes(nn, mesh, frame);
  s += "      </Grid>\n";
  return s;
}

}  // namespace

// ---- selection ----------------------------------------------------------------------------------

FieldWriter::FieldWriter(const Model& model, FieldOptions opt) : opt_(std::move(opt)) {
  if (opt_.name.empty() || opt_.name.find('/') != std::string::npos)
    throw InputError("field output: name '" + opt_.name + "' must be a plain file name");
  if (opt_.dir.empty()) opt_.dir = ".";
  const int num_parts = static_cast<int>(model.registry.parts.size());
  std::vector<char> want(static_cast<std::size_t>(num_parts), opt_.parts.empty() ? 1 : 0);
  for (int p : opt_.parts) {
    if (p < 0 || p >= num_parts)
      throw InputError(
          fmt::format("field output: part index {} out of range (the model has {} "
                      "parts)",
                      p, num_parts));
    want[static_cast<std::size_t>(p)] = 1;
  }
  node_local_.assign(model.num_nodes(), -1);
  for (std::size_t gi = 0; gi < model.groups.size(); ++gi) {
    const HexGroup& g = model.groups[gi];
    if (g.part < 0 || !want[static_cast<std::size_t>(g.part)] || g.num_elem == 0) continue;
    groups_.push_back(static_cast<int>(gi));
    num_cells_ += g.num_elem;
    has_plastic_ = has_plastic_ || is_plastic(g.material);
    for (int k = 0; k < 8; ++k)
      for (std::size_t e = 0; e < g.num_elem; ++e)
        node_local_[static_cast<std::size_t>(g.conn[static_cast<std::size_t>(k)][e])] = 0;
  }
  for (std::size_t gi = 0; gi < model.shells.size(); ++gi) {
    const ShellGroup& g = model.shells[gi];
    if (!want[static_cast<std::size_t>(g.part)] || g.num_elem == 0) continue;
    shell_groups_.push_back(static_cast<int>(gi));
    num_shells_ += g.num_elem;
    shell_plastic_ = shell_plastic_ || g.control.layout.eps >= 0;
    for (std::size_t k = 0; k < 4; ++k)
      for (std::size_t e = 0; e < g.num_elem; ++e)
        node_local_[static_cast<std::size_t>(g.conn[k][e])] = 0;
  }
  for (std::size_t i = 0; i < node_local_.size(); ++i)
    if (node_local_[i] == 0) {
      node_local_[i] = static_cast<std::int32_t>(node_index_.size());
      node_index_.push_back(static_cast<std::int32_t>(i));
    }
  num_particles_ = opt_.particles ? model.particles.size() : 0;
  if (num_cells_ == 0 && num_shells_ == 0 && num_particles_ == 0)
    throw InputError(
        "field output: nothing to write (no elements in the chosen parts and no "
        "particles)");
  const std::size_t m = node_index_.size(), n = num_cells_;
  xyz_.resize(3 * m);
  disp_.resize(3 * m);
  vel_.resize(3 * m);
  stress_.resize(6 * n);
  vm_.resize(n);
  eps_p_.resize(has_plastic_ ? n : 0);
  eroded_.resize(n);
  sstress_.resize(6 * num_shells_);
  svm_.resize(num_shells_);
  seps_.resize(shell_plastic_ ? num_shells_ : 0);
  seroded_.resize(num_shells_);
  if (num_shells_ > 0)
    for (auto* v : {&spx_, &spy_, &spz_}) v->assign(model.num_nodes(), 0.0);
}

std::string FieldWriter::xmf_path() const {
  return (fs::path(opt_.dir) / (opt_.name + ".xmf")).string();
}
std::string FieldWriter::mesh_path() const {
  return (fs::path(opt_.dir) / opt_.name / "mesh.h5").string();
}
std::string FieldWriter::frame_path(std::size_t k) const {
  return (fs::path(opt_.dir) / opt_.name / fmt::format("frame_{:06d}.h5", k)).string();
}

bool FieldWriter::due(double t) const {
  if (frames_.empty() || opt_.interval <= 0.0) return true;
  return t >= next_time_ - 1e-9 * opt_.interval;
}

bool FieldWriter::maybe_write(const Solver& s, bool force) {
  if (!force && !due(s.time())) return false;
  if (!frames_.empty() && frames_.back().cycle == s.cycle() && frames_.back().time == s.time())
    return false;  // this state is written already (a forced last frame on a due cycle)
  write(s);
  return true;
}

// ---- gathering ----------------------------------------------------------------------------------

void FieldWriter::gather_cells(const Model& m) {
  std::size_t c = 0;
  for (int gi : groups_) {
    const HexGroup& g = m.groups[static_cast<std::size_t>(gi)];
    const bool plastic = is_plastic(g.material);
    for (std::size_t e = 0; e < g.num_elem; ++e, ++c) {
      const Sym6<double> s{g.sig[0][e], g.sig[1][e], g.sig[2][e],
                           g.sig[3][e], g.sig[4][e], g.sig[5][e]};
      for (std::size_t k = 0; k < 6; ++k) stress_[6 * c + k] = g.sig[k][e];
      vm_[c] = std::sqrt(std::max(von_mises_sq(s), 0.0));
      if (has_plastic_) eps_p_[c] = plastic ? g.state(kJcPlasticStrain, e) : 0.0;
      eroded_[c] = g.alive_state >= 0 && g.state(g.alive_state, e) == 0.0 ? 1 : 0;
    }
  }
}

void FieldWriter::gather_shells(const Model& m) {
  if (num_shells_ == 0) return;
  // the frames from the positions being written (xyz_, by output node)
  std::vector<double>&px = spx_, &py = spy_, &pz = spz_;
  for (std::size_t j = 0; j < node_index_.size(); ++j) {
    const auto i = static_cast<std::size_t>(node_index_[j]);
    px[i] = xyz_[3 * j];
    py[i] = xyz_[3 * j + 1];
    pz[i] = xyz_[3 * j + 2];
  }
  std::size_t c = 0;
  for (int gi : shell_groups_) {
    const ShellGroup& g = m.shells[static_cast<std::size_t>(gi)];
    for (std::size_t e = 0; e < g.num_elem; ++e, ++c) {
      const ShellFrame<double> f = shell_frame_at(g, e, px.data(), py.data(), pz.data());
      const Sym6<double> mean = shell_stress_global(g, e, -1, f);
      const double* sv = &mean.xx;
      for (std::size_t k = 0; k < 6; ++k) sstress_[6 * c + k] = sv[k];
      double vm = 0.0;
      for (int k = 0; k < g.control.nip; ++k)
        vm = std::max(vm, von_mises_sq(shell_stress_global(g, e, k, f)));
      svm_[c] = std::sqrt(vm);
      if (shell_plastic_) seps_[c] = shell_max_plastic_strain(g, e);
      seroded_[c] = g.alive(e) ? 0 : 1;
    }
  }
}

void FieldWriter::gather_particles(const Model& m, const Solver* s) {
  const ParticleStore& ps = m.particles;
  const std::size_t np = opt_.particles ? ps.size() : 0;
  num_particles_ = np;
  pxyz_.resize(3 * np);
  pvel_.resize(3 * np);
  prho_.resize(np);
  pp_.resize(np);
  pid_.resize(np);
  pmat_.resize(np);
  // The state at t_n from the leapfrog state (engine/sph.hpp): x_n = x_{n+1} - dt_next v_{n+1/2}
  // and, for free particles, v_n = v_{n+1/2} - dt_mid/2 f_n / m; fixed particles and images
  // move at their stored velocity.
  const double dt_next = s ? s->dt() : 0.0;
  const double dt_mid = s ? 0.5 * (s->dt_prev() + s->dt()) : 0.0;
  const std::vector<std::uint8_t>* kinds =
      s && s->sph() && s->sph()->kinds().size() == np ? &s->sph()->kinds() : nullptr;
  for (std::size_t i = 0; i < np; ++i) {
    const double v[3] = {ps.vx[i], ps.vy[i], ps.vz[i]};
    const double x[3] = {ps.x[i], ps.y[i], ps.z[i]};
    const double f[3] = {ps.fx[i], ps.fy[i], ps.fz[i]};
    const bool free = kinds ? (*kinds)[i] == 0 : true;
    const double k = s && free && ps.mass[i] > 0.0 ? 0.5 * dt_mid / ps.mass[i] : 0.0;
    for (std::size_t d = 0; d < 3; ++d) {
      pxyz_[3 * i + d] = x[d] - dt_next * v[d];
      pvel_[3 * i + d] = v[d] - k * f[d];
    }
    prho_[i] = ps.rho[i];
    pp_[i] = ps.p[i];
    pid_[i] = i < ps.ext_id.size() ? ps.ext_id[i] : static_cast<std::int64_t>(i);
    pmat_[i] = i < ps.material.size() ? ps.material[i] : 0;
  }
}

void FieldWriter::write(const Solver& s) {
  const Model& m = s.model();
  const NodeStore& n = m.nodes;
  for (std::size_t j = 0; j < node_index_.size(); ++j) {
    const auto i = static_cast<std::size_t>(node_index_[j]);
    double pos[3], vel[3];
    s.node_state(i, pos, vel);
    const double x0[3] = {n.x0[i], n.y0[i], n.z0[i]};
    for (std::size_t d = 0; d < 3; ++d) {
      xyz_[3 * j + d] = pos[d];
      disp_[3 * j + d] = pos[d] - x0[d];
      vel_[3 * j + d] = vel[d];
    }
  }
  gather_cells(m);
  gather_shells(m);
  gather_particles(m, &s);
  if (!mesh_written_) write_mesh(m);
  write_frame_file(s.time(), s.cycle());
}

void FieldWriter::write(const Model& m, double time, std::int64_t cycle) {
  const NodeStore& n = m.nodes;
  for (std::size_t j = 0; j < node_index_.size(); ++j) {
    const auto i = static_cast<std::size_t>(node_index_[j]);
    const double pos[3] = {n.x[i], n.y[i], n.z[i]};
    const double x0[3] = {n.x0[i], n.y0[i], n.z0[i]};
    const double vel[3] = {n.vx[i], n.vy[i], n.vz[i]};
    for (std::size_t d = 0; d < 3; ++d) {
      xyz_[3 * j + d] = pos[d];
      disp_[3 * j + d] = pos[d] - x0[d];
      vel_[3 * j + d] = vel[d];
    }
  }
  gather_cells(m);
  gather_shells(m);
  gather_particles(m, nullptr);
  if (!mesh_written_) write_mesh(m);
  write_frame_file(time, cycle);
}

// ---- files --------------------------------------------------------------------------------------

void FieldWriter::write_mesh(const Model& m) {
  const fs::path sub = fs::path(opt_.dir) / opt_.name;
  std::error_code ec;
  fs::create_directories(sub, ec);
  if (ec) throw std::runtime_error(sub.string() + ": cannot create the folder: " + ec.message());
  // Frames of an earlier run in this folder would be mistaken for ours: remove them.
  static const std::regex stale(R"(frame_\d{6}\.h5(\.tmp)?)");
  for (const auto& entry : fs::directory_iterator(sub, ec))
    if (entry.is_regular_file() && std::regex_match(entry.path().filename().string(), stale))
      fs::remove(entry.path(), ec);

  const std::size_t ne = num_cells_, nn = node_index_.size();
  std::vector<std::int32_t> conn(8 * ne), part(ne);
  std::vector<std::int64_t> elem_id(ne), node_id(nn);
  std::vector<double> xyz0(3 * nn);
  std::size_t c = 0;
  for (int gi : groups_) {
    const HexGroup& g = m.groups[static_cast<std::size_t>(gi)];
    for (std::size_t e = 0; e < g.num_elem; ++e, ++c) {
      for (std::size_t k = 0; k < 8; ++k)
        conn[8 * c + k] = node_local_[static_cast<std::size_t>(g.conn[k][e])];
      part[c] = g.part;
      elem_id[c] = e < g.ext_id.size() ? g.ext_id[e] : static_cast<std::int64_t>(c + 1);
    }
  }
  for (std::size_t j = 0; j < nn; ++j) {
    const auto i = static_cast<std::size_t>(node_index_[j]);
    node_id[j] = i < m.nodes.ext_id.size() ? m.nodes.ext_id[i] : static_cast<std::int64_t>(i + 1);
    xyz0[3 * j] = m.nodes.x0[i];
    xyz0[3 * j + 1] = m.nodes.y0[i];
    xyz0[3 * j + 2] = m.nodes.z0[i];
  }
  std::string part_names;
  for (std::size_t p = 0; p < m.registry.parts.size(); ++p)
    part_names += (p ? "\n" : "") + m.registry.parts[p].name;
  mesh_particles_ = num_particles_;
  std::vector<std::int32_t> pconn(mesh_particles_);
  for (std::size_t i = 0; i < pconn.size(); ++i) pconn[i] = static_cast<std::int32_t>(i);

  h5::write_atomically(mesh_path(), [&](h5::File& f) {
    f.set_attr("schema", "blunt.fields.mesh");
    f.set_attr("version", kSchemaVersion);
    f.set_attr("num_cells", static_cast<std::int64_t>(ne));
    f.set_attr("num_points", static_cast<std::int64_t>(nn));
    f.set_attr("num_particles", static_cast<std::int64_t>(mesh_particles_));
    const h5::Group hex = f.create_group("hex");
    hex.set_attr("part_names", part_names);
    hex.write<std::int32_t>("connectivity", std::span<const std::int32_t>(conn), ne, 8);
    hex.write<std::int32_t>("part", part);
    hex.write<std::int64_t>("element_id", elem_id);
    const h5::Group nodes = f.create_group("nodes");
    nodes.write<std::int32_t>("index", node_index_);
    nodes.write<std::int64_t>("node_id", node_id);
    nodes.write<double>("xyz0", std::span<const double>(xyz0), nn, 3).set_attr("unit", "m");
    const h5::Group sph = f.create_group("sph");
    sph.write<std::int32_t>("connectivity", std::span<const std::int32_t>(pconn), mesh_particles_,
                            1);
    if (num_shells_ > 0) {
      std::vector<std::int32_t> sconn, spart;
      std::vector<std::int64_t> sid;
      std::vector<double> sthick;
      for (int gi : shell_groups_) {
        const ShellGroup& g = m.shells[static_cast<std::size_t>(gi)];
        for (std::size_t e = 0; e < g.num_elem; ++e) {
          for (std::size_t k = 0; k < 4; ++k)
            sconn.push_back(node_local_[static_cast<std::size_t>(g.conn[k][e])]);
          spart.push_back(g.part);
          sid.push_back(g.ext_id[e]);
          sthick.push_back(g.control.thickness);
        }
      }
      const h5::Group sh = f.create_group("shell");
      sh.set_attr("part_names", part_names);
      sh.write<std::int32_t>("connectivity", std::span<const std::int32_t>(sconn), num_shells_, 4);
      sh.write<std::int32_t>("part", spart);
      sh.write<std::int64_t>("element_id", sid);
      sh.write<double>("thickness", sthick).set_attr("unit", "m");
    }
  });
  mesh_written_ = true;
}

void FieldWriter::write_frame_file(double time, std::int64_t cycle) {
  const std::size_t k = frames_.size();
  h5::WriteOptions opt;
  opt.deflate = opt_.compression;
  const bool own_pconn = num_particles_ != mesh_particles_;
  h5::write_atomically(frame_path(k), [&](h5::File& f) {
    f.set_attr("schema", "blunt.fields.frame");
    f.set_attr("version", kSchemaVersion);
    f.set_attr("time", time);
    f.set_attr("cycle", cycle);
    f.set_attr("frame", static_cast<std::int64_t>(k));
    const h5::Group nodes = f.create_group("nodes");
    put(nodes, "xyz", xyz_, 3, "m", opt);
    put(nodes, "displacement", disp_, 3, "m", opt);
    put(nodes, "velocity", vel_, 3, "m/s", opt);
    const h5::Group hex = f.create_group("hex");
    put(hex, "stress", stress_, 6, "Pa", opt).set_attr("components", "xx yy zz xy yz zx");
    put(hex, "von_mises", vm_, 0, "Pa", opt);
    if (has_plastic_) put(hex, "plastic_strain", eps_p_, 0, "1", opt);
    hex.write<std::uint8_t>("eroded", eroded_, opt).set_attr("unit", "1");
    if (num_shells_ > 0) {
      const h5::Group sh = f.create_group("shell");
      put(sh, "stress", sstress_, 6, "Pa", opt).set_attr("components", "xx yy zz xy yz zx");
      put(sh, "von_mises", svm_, 0, "Pa", opt);
      if (shell_plastic_) put(sh, "plastic_strain", seps_, 0, "1", opt);
      sh.write<std::uint8_t>("eroded", seroded_, opt).set_attr("unit", "1");
    }
    const h5::Group sph = f.create_group("sph");
    put(sph, "xyz", pxyz_, 3, "m", opt);
    put(sph, "velocity", pvel_, 3, "m/s", opt);
    put(sph, "density", prho_, 0, "kg/m^3", opt);
    put(sph, "pressure", pp_, 0, "Pa", opt);
    sph.write<std::int64_t>("particle_id", pid_, opt);
    sph.write<std::int32_t>("material", pmat_, opt);
    if (own_pconn) {  // the particle count changed since mesh.h5 was written
      std::vector<std::int32_t> pconn(num_particles_);
      for (std::size_t i = 0; i < pconn.size(); ++i) pconn[i] = static_cast<std::int32_t>(i);
      sph.write<std::int32_t>("connectivity", std::span<const std::int32_t>(pconn), num_particles_,
                              1);
    }
  });
  frames_.push_back(
      {time, cycle, (fs::path(opt_.name) / fs::path(frame_path(k)).filename()).string()});
  frame_particles_.push_back(own_pconn ? num_particles_ : mesh_particles_);
  frame_xml_.push_back(frame_xml(k));
  if (opt_.interval > 0.0) {
    const double q = std::floor(time / opt_.interval + 1e-9) + 1.0;
    next_time_ = q * opt_.interval;
  }
  write_xmf();
}

std::string FieldWriter::frame_xml(std::size_t k) const {
  const std::string mesh = opt_.name + "/mesh.h5";
  const std::string frame = frames_[k].file;
  const std::size_t ne = num_cells_, nn = node_index_.size(), np = frame_particles_[k];
  std::string s = fmt::format(
      "    <Grid Name=\"frame_{:06d}\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
      "      <Time Value=\"{:.17g}\"/>\n",
      k, frames_[k].time);
  if (ne > 0) s += cell_grid("hex", "Hexahedron", 8, ne, nn, has_plastic_, false, mesh, frame);
  if (num_shells_ > 0)
    s += cell_grid("shell", "Quadrilateral", 4, num_shells_, nn, shell_plastic_, true, mesh, frame);
  if (np > 0) {
    const std::string& conn_file = np == mesh_particles_ ? mesh : frame;
    s += "      <Grid Name=\"sph\" GridType=\"Uniform\">\n";
    s += fmt::format(
        "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" "
        "NodesPerElement=\"1\">\n          {}\n        </Topology>\n",
        np, data_item(np, 1, "Int", 4, conn_file, "/sph/connectivity"));
    s += fmt::format("        <Geometry GeometryType=\"XYZ\">\n          {}\n        </Geometry>\n",
                     data_item(np, 3, "Float", 8, frame, "/sph/xyz"));
    s +=
        attribute("density", "Scalar", "Node", data_item(np, 0, "Float", 8, frame, "/sph/density"));
    s += attribute("pressure", "Scalar", "Node",
                   data_item(np, 0, "Float", 8, frame, "/sph/pressure"));
    s += attribute("velocity", "Vector", "Node",
                   data_item(np, 3, "Float", 8, frame, "/sph/velocity"));
    s += attribute("particle_id", "Scalar", "Node",
                   data_item(np, 0, "Int", 8, frame, "/sph/particle_id"));
    s +=
        attribute("material", "Scalar", "Node", data_item(np, 0, "Int", 4, frame, "/sph/material"));
    s += "      </Grid>\n";
  }
  s += "    </Grid>\n";
  return s;
}

void FieldWriter::write_xmf() const {
  std::string s =
      "<?xml version=\"1.0\" ?>\n"
      "<!-- blunt field output: open in ParaView (Xdmf3 reader); heavy data in HDF5 -->\n"
      "<Xdmf Version=\"3.0\">\n"
      "  <Domain>\n"
      "  <Grid Name=\"" +
      opt_.name + "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const std::string& f : frame_xml_) s += f;
  s += "  </Grid>\n  </Domain>\n</Xdmf>\n";
  write_text_file(xmf_path(), s);
}

// ---- histories ----------------------------------------------------------------------------------

void write_history_h5(const HistoryRecorder& h, const std::string& path,
                      const std::vector<std::pair<std::string, std::string>>& attrs) {
  const auto& cols = h.columns();
  const std::size_t rows = h.num_rows();
  h5::write_atomically(path, [&](h5::File& f) {
    f.set_attr("schema", "blunt.history");
    f.set_attr("version", kSchemaVersion);
    f.set_attr("num_rows", static_cast<std::int64_t>(rows));
    std::string names;
    for (std::size_t c = 0; c < cols.size(); ++c) names += (c ? "\n" : "") + cols[c].name;
    f.set_attr("columns", names);
    for (const auto& [k, v] : attrs) f.set_attr(k, v);
    const h5::Group g = f.create_group("history");
    std::vector<double> col(rows);
    std::vector<std::int64_t> icol(rows);
    for (std::size_t c = 0; c < cols.size(); ++c) {
      std::string name = cols[c].name;
      std::replace(name.begin(), name.end(), '/', '_');  // '/' would make a group
      const bool integer = cols[c].name == "cycle" || cols[c].name == "eroded";
      h5::Dataset d;
      if (integer) {
        for (std::size_t r = 0; r < rows; ++r) icol[r] = static_cast<std::int64_t>(h.at(r, c));
        d = g.write<std::int64_t>(name, icol);
      } else {
        for (std::size_t r = 0; r < rows; ++r) col[r] = h.at(r, c);
        d = g.write<double>(name, col);
      }
      d.set_attr("unit", cols[c].unit);
      d.set_attr("column", static_cast<std::int64_t>(c));
    }
  });
}

}  // namespace blunt
