// The F(4x4, 3x3) transforms written once over a vector type. Included (inside an anonymous namespace) by
// winograd_kernels_{generic,avx2,avx512}.cpp, each of which first defines, for its own vector type V:
//   constexpr int kLanes;  V load(const float*);  void store(float*, V);  V zero();  V add(V, V);  V sub(V, V);
//   V scale(V a, float s) = a * s;  V madd(V a, float s, V c) = a * s + c;  V vmax(V, V);
// The matrices are Lavin and Gray's (interpolation points 0, 1, -1, 2, -2 and infinity):
//   B^T = [4  0 -5  0 1 0]   G = [ 1/4     0     0]   A^T = [1 1  1 1  1 0]
//         [0 -4 -4  1 1 0]       [-1/6  -1/6  -1/6]         [0 1 -1 2 -2 0]
//         [0  4 -4 -1 1 0]       [-1/6   1/6  -1/6]         [0 1  1 4  4 0]
//         [0 -2 -1  2 1 0]       [1/24  1/12   1/6]         [0 1 -1 8 -8 1]
//         [0  2 -1 -2 1 0]       [1/24 -1/12   1/6]
//         [0  4  0 -5 0 1]       [   0     0     1]
// Each transform is applied to the columns, then to the rows, of its small matrix.

// out = B^T x (6 -> 6)
inline void input_1d(const V x[6], V out[6]) {
  const V x1_plus_x2 = add(x[1], x[2]), x1_minus_x2 = sub(x[1], x[2]);
  const V x3_plus_x4 = add(x[3], x[4]), x4_minus_x3 = sub(x[4], x[3]);
  const V x4_minus_x2 = sub(x[4], x[2]), x3_minus_x1 = sub(x[3], x[1]);
  out[0] = madd(x[0], 4.f, madd(x[2], -5.f, x[4]));
  out[1] = madd(x1_plus_x2, -4.f, x3_plus_x4);
  out[2] = madd(x1_minus_x2, 4.f, x4_minus_x3);
  out[3] = madd(x3_minus_x1, 2.f, x4_minus_x2);
  out[4] = madd(x3_minus_x1, -2.f, x4_minus_x2);
  out[5] = madd(x[1], 4.f, madd(x[3], -5.f, x[5]));
}

// out = A^T m (6 -> 4)
inline void output_1d(const V m[6], V out[4]) {
  const V s12 = add(m[1], m[2]), d12 = sub(m[1], m[2]);
  const V s34 = add(m[3], m[4]), d34 = sub(m[3], m[4]);
  out[0] = add(add(m[0], s12), s34);
  out[1] = madd(d34, 2.f, d12);
  out[2] = madd(s34, 4.f, s12);
  out[3] = add(madd(d34, 8.f, d12), m[5]);
}

// out = G g (3 -> 6)
inline void filter_1d(const V g[3], V out[6]) {
  const V g0_plus_g2 = add(g[0], g[2]);
  const V g2_sixth_plus_g0_24th = madd(g[0], 1.f / 24.f, scale(g[2], 1.f / 6.f));
  out[0] = scale(g[0], 0.25f);
  out[1] = scale(add(g0_plus_g2, g[1]), -1.f / 6.f);
  out[2] = scale(sub(g0_plus_g2, g[1]), -1.f / 6.f);
  out[3] = madd(g[1], 1.f / 12.f, g2_sixth_plus_g0_24th);
  out[4] = madd(g[1], -1.f / 12.f, g2_sixth_plus_g0_24th);
  out[5] = g[2];
}

void input_tile(const InputTile& a) {
  bool row_in[kAlpha], col_in[kAlpha];
  for (int i = 0; i < kAlpha; ++i) {
    row_in[i] = a.y0 + i >= 0 && a.y0 + i < a.height;
    col_in[i] = a.x0 + i >= 0 && a.x0 + i < a.width;
  }
  for (int c = 0; c < a.n; c += kLanes) {
    V e[kAlpha][kAlpha];  // B^T d
    for (int j = 0; j < kAlpha; ++j) {
      V d[kAlpha], t[kAlpha];
      for (int i = 0; i < kAlpha; ++i) {
        if (row_in[i] && col_in[j]) {
          const ptrdiff_t pixel = static_cast<ptrdiff_t>(a.y0 + i) * a.width + (a.x0 + j);
          d[i] = load(a.src + pixel * static_cast<ptrdiff_t>(a.pixel_stride) + c);
        } else {
          d[i] = zero();
        }
      }
      input_1d(d, t);
      for (int i = 0; i < kAlpha; ++i) e[i][j] = t[i];
    }
    for (int r = 0; r < kAlpha; ++r) {
      V v[kAlpha];
      input_1d(e[r], v);
      for (int s = 0; s < kAlpha; ++s) store(a.dst + (r * kAlpha + s) * a.point_stride + c, v[s]);
    }
  }
}

void output_tile(const OutputTile& a) {
  const int pooled_height = a.height / 2, pooled_width = a.width / 2;
  for (int c = 0; c < a.n; c += kLanes) {
    V f[kTile][kAlpha];  // A^T M
    for (int s = 0; s < kAlpha; ++s) {
      V m[kAlpha], t[kTile];
      for (int r = 0; r < kAlpha; ++r) m[r] = load(a.src + (r * kAlpha + s) * a.point_stride + c);
      output_1d(m, t);
      for (int i = 0; i < kTile; ++i) f[i][s] = t[i];
    }
    const V bias = load(a.bias + c), floor = zero();
    V y[kTile][kTile];
    for (int i = 0; i < kTile; ++i) {
      output_1d(f[i], y[i]);
      for (int j = 0; j < kTile; ++j) y[i][j] = vmax(add(y[i][j], bias), floor);  // + bias, ReLU
    }
    if (a.pool) {
      for (int i = 0; i < kTile / 2; ++i) {
        const int py = a.y0 / 2 + i;
        if (py >= pooled_height) break;
        for (int j = 0; j < kTile / 2; ++j) {
          const int px = a.x0 / 2 + j;
          if (px >= pooled_width) break;
          const V top = vmax(y[2 * i][2 * j], y[2 * i][2 * j + 1]);
          const V bottom = vmax(y[2 * i + 1][2 * j], y[2 * i + 1][2 * j + 1]);
          const size_t pixel = static_cast<size_t>(py) * pooled_width + px;
          store(a.dst + pixel * a.pixel_stride + c, vmax(top, bottom));
        }
      }
    } else {
      for (int i = 0; i < kTile && a.y0 + i < a.height; ++i) {
        for (int j = 0; j < kTile && a.x0 + j < a.width; ++j) {
          const size_t pixel = static_cast<size_t>(a.y0 + i) * a.width + (a.x0 + j);
          store(a.dst + pixel * a.pixel_stride + c, y[i][j]);
        }
      }
    }
  }
}

void filter(const FilterTaps& a) {
  for (int k = 0; k < a.n; k += kLanes) {
    V h[kAlpha][3];  // G g
    for (int v = 0; v < 3; ++v) {
      V g[3], t[kAlpha];
      for (int u = 0; u < 3; ++u) g[u] = load(a.src + (u * 3 + v) * a.tap_stride + k);
      filter_1d(g, t);
      for (int r = 0; r < kAlpha; ++r) h[r][v] = t[r];
    }
    for (int r = 0; r < kAlpha; ++r) {
      V u[kAlpha];
      filter_1d(h[r], u);
      for (int s = 0; s < kAlpha; ++s) store(a.dst + (r * kAlpha + s) * a.point_stride + k, u[s]);
    }
  }
}
