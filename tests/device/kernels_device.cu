// Device-compile check (issue 2, "GPU-ready"): every kernel in kernels/ instantiated for double
// inside __global__ functions. Only compiled (nvcc -c), never run.
#include "kernels/bulk_viscosity.hpp"
#include "kernels/hex8.hpp"
#include "kernels/hex8_element.hpp"
#include "kernels/hourglass.hpp"
#include "kernels/jaumann.hpp"
#include "kernels/materials/elastic.hpp"
#include "kernels/materials/johnson_cook.hpp"
#include "kernels/materials/ogden.hpp"
#include "kernels/materials/prony.hpp"
#include "kernels/shell4.hpp"
#include "kernels/eigen_sym3.hpp"
#include "kernels/sph_kernel.hpp"
#include "kernels/sph_physics.hpp"
#include "kernels/math.hpp"
#include "kernels/tensor.hpp"

namespace {

struct Soa {
  const double *x, *y, *z, *vx, *vy, *vz, *mass;
  double *f, *dt, *vol;
};

__global__ void hex_element_kernel(Soa s, blunt::ElasticParams mat, blunt::HexControl ctl, int n) {
  const int e = blockIdx.x * blockDim.x + threadIdx.x;
  if (e >= n) return;
  double x[8], y[8], z[8], vx[8], vy[8], vz[8];
  for (int a = 0; a < 8; ++a) {
    x[a] = s.x[8 * e + a];
    y[a] = s.y[8 * e + a];
    z[a] = s.z[8 * e + a];
    vx[a] = s.vx[8 * e + a];
    vy[a] = s.vy[8 * e + a];
    vz[a] = s.vz[8 * e + a];
  }
  blunt::HexState<double> st{};
  blunt::HexOutput<double> out;
  blunt::MaterialState<blunt::ElasticParams, double> ms;
  blunt::hex8_update(x, y, z, vx, vy, vz, s.mass[e], mat, ctl, st, ms, out);
  for (int a = 0; a < 8; ++a) s.f[24 * e + a] = out.fx[a] + out.fy[a] + out.fz[a];
  s.dt[e] = out.dt;
  s.vol[e] = out.volume;
}

__global__ void hex_jc_kernel(Soa s, blunt::JohnsonCookParams mat, blunt::HexControl ctl) {
  double x[8], y[8], z[8], vx[8], vy[8], vz[8];
  for (int a = 0; a < 8; ++a) x[a] = y[a] = z[a] = vx[a] = vy[a] = vz[a] = s.x[a];
  blunt::HexState<double> st{};
  blunt::MaterialState<blunt::JohnsonCookParams, double> ms{};
  blunt::HexOutput<double> out;
  blunt::hex8_update(x, y, z, vx, vy, vz, s.mass[0], mat, ctl, st, ms, out);
  s.dt[0] = out.dt + ms.v[0];
}

__global__ void hex_pieces_kernel(const double* in, double* out) {
  double x[8], y[8], z[8], b[3][8];
  for (int a = 0; a < 8; ++a) {
    x[a] = in[a];
    y[a] = in[8 + a];
    z[a] = in[16 + a];
  }
  blunt::HexGeometry<double> g;
  blunt::hex_geometry(x, y, z, g);
  blunt::hex_gradient(g, b[0], b[1], b[2]);
  double modes[8], back[8];
  blunt::hex_modes(x, modes);
  blunt::hex_unmodes(modes, back);
  blunt::Vec3<double> ev[8];
  for (int k = 0; k < 8; ++k) ev[k] = g.e[k];
  const blunt::Mat3<double> l = blunt::hex_velocity_gradient_v(g, ev);
  const blunt::Mat3<double> fdef = blunt::hex_deformation_gradient(g, g);
  blunt::Vec3<double> q[4];
  blunt::hourglass_velocities(g, ev, l, q);
  const blunt::Sym6<double> s = blunt::jaumann_rotate(blunt::sym(l), blunt::skew_axial(l), 1e-6);
  blunt::MaterialState<blunt::ElasticParams, double> no_state;
  const blunt::Sym6<double> s2 =
      blunt::material_update(blunt::ElasticParams{1000.0, 1e6, 1e6}, s, blunt::deviator(s), 1e-6, no_state);
  const blunt::BulkViscosity bv;
  out[0] = fdef.a[0][0] + g.volume + blunt::hex_gradient_norm_sq(g) + blunt::hex_max_face_area_sq(x, y, z) +
           b[0][0] + back[0] + q[0].x + blunt::von_mises_sq(s2) +
           blunt::bulk_viscosity_pressure(bv, 1000.0, 1e-3, 50.0, -10.0) +
           blunt::courant_time_step(bv, 1e-3, 50.0, -10.0) + blunt::math::abs(s2.xy);
}

__global__ void johnson_cook_kernel(blunt::JohnsonCookParams p, double* sig, double* eps_p,
                                    double* temp, int n) {
  const int e = blockIdx.x * blockDim.x + threadIdx.x;
  if (e >= n) return;
  const blunt::Sym6<double> trial{sig[6 * e], sig[6 * e + 1], sig[6 * e + 2],
                                  sig[6 * e + 3], sig[6 * e + 4], sig[6 * e + 5]};
  const blunt::Sym6<double> s = blunt::jc_radial_return(p, trial, eps_p[e], 100.0, temp[e]);
  sig[6 * e] = s.xx + blunt::jc_flow_stress(p, eps_p[e], 100.0, temp[e]) * blunt::jc_failed(p, eps_p[e]);
}

__global__ void ogden_kernel(blunt::OgdenParams p, const double* f, double* sig, int n) {
  const int e = blockIdx.x * blockDim.x + threadIdx.x;
  if (e >= n) return;
  blunt::Mat3<double> fm;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) fm.a[i][j] = f[9 * e + 3 * i + j];
  const blunt::Sym6<double> s = blunt::ogden_cauchy_stress(p, fm);
  double e0, e1, e2;
  blunt::sym3_eigenvalues(s, e0, e1, e2);
  blunt::PronyParams pr;
  blunt::Sym6<double> h[blunt::PronyParams::kMaxTerms] = {};
  const blunt::Sym6<double> v = blunt::prony_update(pr, s, s, h, 1e-6);
  sig[e] = s.xx + e0 + e1 + e2 + p.shear_modulus() + v.xx;
}

struct ShellSoa {
  const double *x, *v, *w;  // 12 values per element: 4 nodes x 3 components
  double *state, *f, *dt;
};

template <class Mat>
__global__ void shell_kernel(ShellSoa s, Mat mat, blunt::ShellControl ctl, int n) {
  const int e = blockIdx.x * blockDim.x + threadIdx.x;
  if (e >= n) return;
  blunt::ShellNodes<double> nd;
  for (int a = 0; a < 4; ++a) {
    nd.x[a] = s.x[12 * e + 3 * a];
    nd.y[a] = s.x[12 * e + 3 * a + 1];
    nd.z[a] = s.x[12 * e + 3 * a + 2];
    nd.vx[a] = s.v[12 * e + 3 * a];
    nd.vy[a] = s.v[12 * e + 3 * a + 1];
    nd.vz[a] = s.v[12 * e + 3 * a + 2];
    nd.wx[a] = s.w[12 * e + 3 * a];
    nd.wy[a] = s.w[12 * e + 3 * a + 1];
    nd.wz[a] = s.w[12 * e + 3 * a + 2];
  }
  double st[blunt::kShellMaxState];
  for (int i = 0; i < ctl.layout.count; ++i) st[i] = s.state[blunt::kShellMaxState * e + i];
  double e_int = 0.0, e_hg = 0.0;
  blunt::ShellOutput<double> out;
  blunt::shell4_update(nd, mat, ctl, st, e_int, e_hg, out);
  for (int i = 0; i < ctl.layout.count; ++i) s.state[blunt::kShellMaxState * e + i] = st[i];
  for (int a = 0; a < 4; ++a)
    s.f[24 * e + a] = out.fx[a] + out.fy[a] + out.fz[a] + out.mx[a] + out.my[a] + out.mz[a];
  s.dt[e] = out.dt + out.area + e_int + e_hg;
}

__global__ void shell_pieces_kernel(const double* in, double* out) {
  blunt::ShellFrame<double> f;
  blunt::shell_frame(in, in + 4, in + 8, f);
  double zeta, w;
  blunt::shell_gauss_point(5, 2, zeta, w);
  double sxx = in[0], syy = in[1], sxy = in[2], eps = in[3], temp = 293.0;
  blunt::jc_plane_stress_return(blunt::JohnsonCookParams{}, blunt::ShellModuli{}, sxx, syy, sxy,
                                eps, 100.0, temp);
  out[0] = f.area + f.e3.z + zeta + w + sxx + syy + sxy + eps;
}

}  // namespace

void launch_all(Soa s, blunt::ElasticParams m, blunt::HexControl c, int n, const double* in,
                double* out) {
  hex_element_kernel<<<(n + 127) / 128, 128>>>(s, m, c, n);
  hex_pieces_kernel<<<1, 1>>>(in, out);
  hex_jc_kernel<<<1, 1>>>(s, blunt::JohnsonCookParams{}, c);
  johnson_cook_kernel<<<1, 32>>>(blunt::JohnsonCookParams{}, out, out, out, 1);
  ogden_kernel<<<1, 32>>>(blunt::OgdenParams{}, in, out, 1);
  const ShellSoa ss{in, in, in, out, out, out};
  shell_kernel<<<1, 32>>>(ss, m, blunt::ShellControl{}, 1);
  shell_kernel<<<1, 32>>>(ss, blunt::JohnsonCookParams{}, blunt::ShellControl{}, 1);
  shell_pieces_kernel<<<1, 1>>>(in, out);
}
