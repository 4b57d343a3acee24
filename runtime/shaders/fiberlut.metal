// Generated from fiberlut.wgsl by naga 30.0.2 (MSL 2.1); do not edit.
// Regenerate: cargo run -p fiberlut-wgpu --example gen_shaders (docs/engines.md).
// language: metal2.1
#include <metal_stdlib>
#include <simd/simd.h>

using metal::uint;

struct _mslBufferSizes {
    uint size5;
    uint size6;
};

struct FlutAxis {
    float x0_;
    float scale;
    float lo;
    float hi;
    uint nodes;
    uint warp;
    uint reserved0_;
    uint reserved1_;
};
struct type_2 {
    FlutAxis inner[3];
};
struct FlutMaterial {
    type_2 params;
    FlutAxis theta_i;
    FlutAxis theta_o;
    FlutAxis phi;
    metal::uint4 slot_lobe;
    uint n_params;
    uint n_slots;
    uint representation;
    uint mirror;
    uint param_nodes;
    uint table_grey;
    uint reserved1_;
    uint reserved2_;
    metal::uint4 reserved3_;
};
struct FlutLod {
    uint lobe_mask;
    float blur;
};
struct type_6 {
    metal::float3 inner[4];
};
struct FlutEval {
    type_6 lobes;
    metal::float3 isotropic;
    metal::packed_float3 total;
    float pdf;
};
struct FlutCell {
    uint i;
    float t;
};
struct type_8 {
    float inner[16];
};
struct type_9 {
    uint inner[16];
};
struct FlutCorners {
    uint n;
    type_8 w;
    type_9 param;
    type_9 theta_i;
};
struct FlutRecord {
    metal::packed_float3 n;
    float theta_cone;
    float sigma;
    char _pad3[12];
};
struct FlutPoint {
    float theta_i;
    float theta_o;
    float phi;
    float reserved;
    metal::float4 params;
};
struct FlutHarness {
    uint lobe_mask;
    float blur;
    uint count;
    uint reserved;
};
typedef FlutPoint type_12[1];
typedef metal::float4 type_13[1];
constant float FLUT_PI = 3.1415927;
constant float FLUT_HALF_PI = 1.5707964;
constant float FLUT_INV_4PI = 0.07957747;
constant float FLUT_V_MIN = 0.0000000001;
constant float FLUT_V_MAX = 1000000000000.0;

bool flut_is_finite(
    float x
) {
    return (as_type<uint>(x) & 2139095040u) != 2139095040u;
}

bool flut_is_nan(
    float x_1
) {
    return (as_type<uint>(x_1) & 2147483647u) > 2139095040u;
}

float flut_clamp(
    float x_2,
    float lo,
    float hi
) {
    bool _e3 = flut_is_nan(x_2);
    if (_e3) {
        return lo;
    }
    return metal::min(metal::max(x_2, lo), hi);
}

float flut_sin(
    float x_3
) {
    float x2_ = x_3 * x_3;
    return x_3 * (1.0 + (x2_ * (-0.16666667 + (x2_ * (0.008333334 + (x2_ * (-0.0001984127 + (x2_ * (0.0000027557319 + (x2_ * (-0.000000025052108 + (x2_ * 0.00000000016059044))))))))))));
}

float flut_cos(
    float theta
) {
    float _e4 = flut_sin(FLUT_HALF_PI - metal::abs(theta));
    return _e4;
}

float flut_expm1_(
    float x_4
) {
    if (metal::abs(x_4) < 0.1) {
        return x_4 * (1.0 + (x_4 * (0.5 + (x_4 * (0.16666667 + (x_4 * (0.041666668 + (x_4 * (0.008333334 + (x_4 * (0.0013888889 + (x_4 * 0.0001984127))))))))))));
    }
    return metal::exp(x_4) - 1.0;
}

float flut_wrap_angle(
    float x_5
) {
    float y = (x_5 + FLUT_PI) - (6.2831855 * metal::floor((x_5 + FLUT_PI) / 6.2831855));
    float w = y - FLUT_PI;
    return (w <= -3.1415927) ? (w + 6.2831855) : w;
}

float flut_i0_minus_one_small(
    float x_6
) {
    float t = x_6 / 3.75;
    float t2_ = t * t;
    return t2_ * (3.5156229 + (t2_ * (3.0899425 + (t2_ * (1.2067492 + (t2_ * (0.2659732 + (t2_ * (0.0360768 + (t2_ * 0.0045813))))))))));
}

float flut_sqrt_x_i0e_large(
    float x_7
) {
    float t_1 = 3.75 / x_7;
    return 0.3989423 + (t_1 * (0.01328592 + (t_1 * (0.00225319 + (t_1 * (-0.00157565 + (t_1 * (0.00916281 + (t_1 * (-0.02057706 + (t_1 * (0.02635537 + (t_1 * (-0.01647633 + (t_1 * 0.00392377)))))))))))))));
}

float flut_mc(
    float theta_o,
    float cos_o,
    float theta_c,
    float v
) {
    float norm = {};
    float k_5 = 1.0 / metal::clamp(v, FLUT_V_MIN, FLUT_V_MAX);
    float _e12 = flut_sin((theta_o - theta_c) * 0.5);
    float _e13 = flut_cos(theta_c);
    float a_1 = (k_5 * metal::max(_e13, 0.0)) * cos_o;
    norm = k_5;
    if (k_5 <= 9.0) {
        float _e23 = flut_expm1_(-2.0 * k_5);
        norm = k_5 / -(_e23);
    }
    float e = ((-2.0 * k_5) * _e12) * _e12;
    if (a_1 <= 3.75) {
        float _e32 = norm;
        float _e36 = flut_i0_minus_one_small(a_1);
        return (_e32 * metal::exp(e - a_1)) * (1.0 + _e36);
    }
    float _e40 = norm;
    float _e43 = flut_sqrt_x_i0e_large(a_1);
    return ((_e40 * metal::exp(e)) * _e43) / metal::sqrt(a_1);
}

uint naga_f2u32(float value) {
    return static_cast<uint>(metal::clamp(value, 0.0, 4294967000.0));
}

FlutCell flut_locate_x(
    FlutAxis g,
    float x_8
) {
    if (g.nodes < 2u) {
        return FlutCell {0u, 0.0};
    }
    float s_1 = metal::clamp((x_8 - g.x0_) * g.scale, 0.0, static_cast<float>(g.nodes - 1u));
    uint i = metal::min(naga_f2u32(s_1), g.nodes - 2u);
    return FlutCell {i, metal::clamp(s_1 - static_cast<float>(i), 0.0, 1.0)};
}

FlutCell flut_locate(
    FlutAxis g_1,
    float v_1
) {
    float x_9 = {};
    float _e4 = flut_clamp(v_1, g_1.lo, g_1.hi);
    x_9 = _e4;
    if (g_1.warp == 1u) {
        float _e9 = flut_sin(_e4);
        x_9 = _e9;
    }
    float _e10 = x_9;
    FlutCell _e11 = flut_locate_x(g_1, _e10);
    return _e11;
}

FlutCorners flut_corners(
    metal::float3 params,
    float theta_i,
    constant FlutMaterial& flut_material
) {
    FlutCorners c = {};
    uint a = 0u;
    uint k = {};
    uint k_1 = 0u;
    c.n = 1u;
    c.w.inner[0] = 1.0;
    c.param.inner[0] = 0u;
    c.theta_i.inner[0] = 0u;
    uint2 loop_bound = uint2(4294967295u);
    bool loop_init = true;
    while(true) {
        if (metal::all(loop_bound == uint2(0u))) { break; }
        loop_bound -= uint2(loop_bound.y == 0u, 1u);
        if (!loop_init) {
            uint _e84 = a;
            a = _e84 + 1u;
        }
        loop_init = false;
        uint _e16 = a;
        uint _e19 = flut_material.n_params;
        if (_e16 < _e19) {
        } else {
            break;
        }
        {
            uint _e23 = a;
            FlutAxis g_2 = flut_material.params.inner[_e23];
            if (g_2.nodes < 2u) {
                continue;
            }
            uint _e29 = a;
            FlutCell _e31 = flut_locate(g_2, params[_e29]);
            uint m = c.n;
            k = 0u;
            uint2 loop_bound_1 = uint2(4294967295u);
            bool loop_init_1 = true;
            while(true) {
                if (metal::all(loop_bound_1 == uint2(0u))) { break; }
                loop_bound_1 -= uint2(loop_bound_1.y == 0u, 1u);
                if (!loop_init_1) {
                    uint _e78 = k;
                    k = _e78 + 1u;
                }
                loop_init_1 = false;
                uint _e36 = k;
                if (_e36 < m) {
                } else {
                    break;
                }
                {
                    uint _e39 = k;
                    uint _e41 = c.param.inner[_e39];
                    uint base = (_e41 * g_2.nodes) + _e31.i;
                    uint _e47 = k;
                    float w_1 = c.w.inner[_e47];
                    uint _e51 = k;
                    c.param.inner[_e51] = base;
                    uint _e54 = k;
                    c.w.inner[_e54] = w_1 * (1.0 - _e31.t);
                    uint _e61 = k;
                    c.param.inner[m + _e61] = base + 1u;
                    uint _e67 = k;
                    c.w.inner[m + _e67] = w_1 * _e31.t;
                    uint _e73 = k;
                    c.theta_i.inner[m + _e73] = 0u;
                }
            }
            c.n = 2u * m;
        }
    }
    FlutAxis _e88 = flut_material.theta_i;
    FlutCell _e89 = flut_locate(_e88, theta_i);
    uint m_1 = c.n;
    uint2 loop_bound_2 = uint2(4294967295u);
    bool loop_init_2 = true;
    while(true) {
        if (metal::all(loop_bound_2 == uint2(0u))) { break; }
        loop_bound_2 -= uint2(loop_bound_2.y == 0u, 1u);
        if (!loop_init_2) {
            uint _e133 = k_1;
            k_1 = _e133 + 1u;
        }
        loop_init_2 = false;
        uint _e94 = k_1;
        if (_e94 < m_1) {
        } else {
            break;
        }
        {
            uint _e97 = k_1;
            float w_2 = c.w.inner[_e97];
            uint _e101 = k_1;
            c.theta_i.inner[_e101] = _e89.i;
            uint _e105 = k_1;
            c.w.inner[_e105] = w_2 * (1.0 - _e89.t);
            uint _e112 = k_1;
            uint _e116 = k_1;
            uint _e118 = c.param.inner[_e116];
            c.param.inner[m_1 + _e112] = _e118;
            uint _e120 = k_1;
            c.theta_i.inner[m_1 + _e120] = _e89.i + 1u;
            uint _e127 = k_1;
            c.w.inner[m_1 + _e127] = w_2 * _e89.t;
        }
    }
    c.n = 2u * m_1;
    FlutCorners _e138 = c;
    return _e138;
}

FlutRecord flut_lobe_record(
    uint slot,
    FlutCorners c_1,
    FlutCell phi,
    float theta_i_1,
    constant FlutMaterial& flut_material,
    metal::texture2d_array<float, metal::access::sample> flut_table,
    metal::texture2d_array<float, metal::access::sample> flut_sigma
) {
    metal::float4 acc = metal::float4(0.0);
    float sig = 0.0;
    uint k_2 = 0u;
    uint2 loop_bound_3 = uint2(4294967295u);
    bool loop_init_3 = true;
    while(true) {
        if (metal::all(loop_bound_3 == uint2(0u))) { break; }
        loop_bound_3 -= uint2(loop_bound_3.y == 0u, 1u);
        if (!loop_init_3) {
            uint _e73 = k_2;
            k_2 = _e73 + 1u;
        }
        loop_init_3 = false;
        uint _e11 = k_2;
        if (_e11 < c_1.n) {
        } else {
            break;
        }
        {
            uint _e15 = k_2;
            float w_3 = c_1.w.inner[_e15];
            if (w_3 == 0.0) {
                continue;
            }
            uint _e21 = flut_material.param_nodes;
            uint _e24 = k_2;
            uint layer = (slot * _e21) + c_1.param.inner[_e24];
            uint _e28 = k_2;
            uint y_1 = c_1.theta_i.inner[_e28];
            float w0_ = w_3 * (1.0 - phi.t);
            float w1_ = w_3 * phi.t;
            metal::float4 a0_ = flut_table.read(metal::uint2(metal::uint2(phi.i, y_1)), layer, 0);
            metal::float4 a1_ = flut_table.read(metal::uint2(metal::uint2(phi.i + 1u, y_1)), layer, 0);
            metal::float4 _e48 = acc;
            acc = _e48 + ((w0_ * a0_) + (w1_ * a1_));
            metal::float4 _e57 = flut_sigma.read(metal::uint2(metal::uint2(phi.i, y_1)), layer, 0);
            float s0_ = _e57.x;
            metal::float4 _e65 = flut_sigma.read(metal::uint2(metal::uint2(phi.i + 1u, y_1)), layer, 0);
            float s1_ = _e65.x;
            float _e67 = sig;
            sig = _e67 + ((w0_ * s0_) + (w1_ * s1_));
        }
    }
    metal::float4 _e75 = acc;
    float _e78 = acc.w;
    float _e83 = sig;
    return FlutRecord {_e75.xyz, metal::clamp(_e78 - theta_i_1, -1.5707964, FLUT_HALF_PI), _e83};
}

metal::float3 flut_dense_value(
    uint slot_1,
    FlutCorners c_2,
    FlutCell x_10,
    FlutCell phi_1,
    constant FlutMaterial& flut_material,
    metal::texture2d_array<float, metal::access::sample> flut_table
) {
    metal::float3 r = metal::float3(0.0);
    uint k_3 = 0u;
    float w00_ = (1.0 - x_10.t) * (1.0 - phi_1.t);
    float w01_ = (1.0 - x_10.t) * phi_1.t;
    float w10_ = x_10.t * (1.0 - phi_1.t);
    float w11_ = x_10.t * phi_1.t;
    uint2 loop_bound_4 = uint2(4294967295u);
    bool loop_init_4 = true;
    while(true) {
        if (metal::all(loop_bound_4 == uint2(0u))) { break; }
        loop_bound_4 -= uint2(loop_bound_4.y == 0u, 1u);
        if (!loop_init_4) {
            uint _e101 = k_3;
            k_3 = _e101 + 1u;
        }
        loop_init_4 = false;
        uint _e29 = k_3;
        if (_e29 < c_2.n) {
        } else {
            break;
        }
        {
            uint _e33 = k_3;
            float w_4 = c_2.w.inner[_e33];
            if (w_4 == 0.0) {
                continue;
            }
            uint _e39 = flut_material.param_nodes;
            uint _e42 = k_3;
            uint _e48 = flut_material.theta_i.nodes;
            uint _e51 = k_3;
            uint layer_1 = (((slot_1 * _e39) + c_2.param.inner[_e42]) * _e48) + c_2.theta_i.inner[_e51];
            metal::float4 _e59 = flut_table.read(metal::uint2(metal::uint2(phi_1.i, x_10.i)), layer_1, 0);
            metal::float3 a_2 = _e59.xyz;
            metal::float4 _e68 = flut_table.read(metal::uint2(metal::uint2(phi_1.i + 1u, x_10.i)), layer_1, 0);
            metal::float3 b = _e68.xyz;
            metal::float4 _e77 = flut_table.read(metal::uint2(metal::uint2(phi_1.i, x_10.i + 1u)), layer_1, 0);
            metal::float3 d = _e77.xyz;
            metal::float4 _e88 = flut_table.read(metal::uint2(metal::uint2(phi_1.i + 1u, x_10.i + 1u)), layer_1, 0);
            metal::float3 e_1 = _e88.xyz;
            metal::float3 _e90 = r;
            r = _e90 + (w_4 * ((((w00_ * a_2) + (w01_ * b)) + (w10_ * d)) + (w11_ * e_1)));
        }
    }
    uint _e105 = flut_material.table_grey;
    if (_e105 != 0u) {
        metal::float3 _e108 = r;
        return _e108.xxx;
    }
    metal::float3 _e110 = r;
    return _e110;
}

FlutEval flut_eval(
    float theta_i_in,
    float theta_o_in,
    float phi_in,
    metal::float3 params_1,
    FlutLod lod,
    constant FlutMaterial& flut_material,
    metal::texture2d_array<float, metal::access::sample> flut_table,
    metal::texture2d_array<float, metal::access::sample> flut_sigma,
    metal::texture2d_array<float, metal::access::sample> flut_albedo
) {
    FlutEval out = {};
    bool local = {};
    bool local_1 = {};
    float ti = {};
    float to = {};
    bool local_2 = {};
    FlutCell x_11 = FlutCell {0u, 0.0};
    metal::float3 dropped = metal::float3(0.0);
    float kept_mean = 0.0;
    float total_weight = 0.0;
    uint s = 0u;
    metal::float3 albedo = {};
    float weight = {};
    uint k_4 = {};
    metal::float3 v_2 = {};
    bool _e6 = flut_is_finite(theta_i_in);
    if (_e6) {
        bool _e9 = flut_is_finite(theta_o_in);
        local = _e9;
    } else {
        local = false;
    }
    bool _e11 = local;
    if (_e11) {
        bool _e14 = flut_is_finite(phi_in);
        local_1 = _e14;
    } else {
        local_1 = false;
    }
    bool _e16 = local_1;
    if (!(_e16)) {
        FlutEval _e18 = out;
        return _e18;
    }
    ti = metal::clamp(theta_i_in, -1.5707964, FLUT_HALF_PI);
    to = metal::clamp(theta_o_in, -1.5707964, FLUT_HALF_PI);
    uint _e29 = flut_material.mirror;
    if (_e29 != 0u) {
        float _e34 = ti;
        local_2 = _e34 < 0.0;
    } else {
        local_2 = false;
    }
    bool _e38 = local_2;
    if (_e38) {
        float _e39 = ti;
        ti = -(_e39);
        float _e41 = to;
        to = -(_e41);
    }
    float _e43 = ti;
    FlutCorners _e44 = flut_corners(params_1, _e43, flut_material);
    FlutAxis _e47 = flut_material.phi;
    float _e48 = flut_wrap_angle(phi_in);
    FlutCell _e50 = flut_locate(_e47, metal::abs(_e48));
    uint _e53 = flut_material.representation;
    bool dense = _e53 == 1u;
    if (dense) {
        FlutAxis _e62 = flut_material.theta_o;
        float _e63 = to;
        float _e64 = flut_sin(_e63);
        FlutCell _e65 = flut_locate_x(_e62, _e64);
        x_11 = _e65;
    }
    float _e69 = flut_clamp(lod.blur, 0.0, 1000.0);
    float blur2_ = _e69 * _e69;
    float _e71 = to;
    float _e72 = flut_cos(_e71);
    float cos_o_1 = metal::max(_e72, 0.0);
    uint2 loop_bound_5 = uint2(4294967295u);
    bool loop_init_5 = true;
    while(true) {
        if (metal::all(loop_bound_5 == uint2(0u))) { break; }
        loop_bound_5 -= uint2(loop_bound_5.y == 0u, 1u);
        if (!loop_init_5) {
            uint _e200 = s;
            s = _e200 + 1u;
        }
        loop_init_5 = false;
        uint _e84 = s;
        uint _e87 = flut_material.n_slots;
        if (_e84 < _e87) {
        } else {
            break;
        }
        {
            uint _e91 = s;
            uint lobe = flut_material.slot_lobe[_e91];
            albedo = metal::float3(0.0);
            weight = 0.0;
            k_4 = 0u;
            uint2 loop_bound_6 = uint2(4294967295u);
            bool loop_init_6 = true;
            while(true) {
                if (metal::all(loop_bound_6 == uint2(0u))) { break; }
                loop_bound_6 -= uint2(loop_bound_6.y == 0u, 1u);
                if (!loop_init_6) {
                    uint _e136 = k_4;
                    k_4 = _e136 + 1u;
                }
                loop_init_6 = false;
                uint _e101 = k_4;
                if (_e101 < _e44.n) {
                } else {
                    break;
                }
                {
                    uint _e106 = k_4;
                    uint _e110 = s;
                    uint _e113 = flut_material.param_nodes;
                    uint _e116 = k_4;
                    metal::float4 a_3 = flut_albedo.read(metal::uint2(metal::uint2(_e44.theta_i.inner[_e106], 0u)), (_e110 * _e113) + _e44.param.inner[_e116], 0);
                    metal::float3 _e121 = albedo;
                    uint _e124 = k_4;
                    albedo = _e121 + (a_3.xyz * _e44.w.inner[_e124]);
                    float _e128 = weight;
                    uint _e131 = k_4;
                    weight = _e128 + (a_3.w * _e44.w.inner[_e131]);
                }
            }
            float _e138 = total_weight;
            float _e139 = weight;
            total_weight = _e138 + _e139;
            if ((lod.lobe_mask & (1u << lobe)) == 0u) {
                metal::float3 _e147 = dropped;
                metal::float3 _e148 = albedo;
                dropped = _e147 + _e148;
                continue;
            }
            v_2 = metal::float3 {};
            if (dense) {
                uint _e152 = s;
                FlutCell _e153 = x_11;
                metal::float3 _e154 = flut_dense_value(_e152, _e44, _e153, _e50, flut_material, flut_table);
                v_2 = _e154;
                float _e155 = kept_mean;
                float _e157 = v_2.x;
                float _e159 = v_2.y;
                float _e162 = v_2.z;
                kept_mean = _e155 + (((_e157 + _e159) + _e162) / 3.0);
            } else {
                uint _e167 = s;
                float _e168 = ti;
                FlutRecord _e169 = flut_lobe_record(_e167, _e44, _e50, _e168, flut_material, flut_table, flut_sigma);
                float _e170 = to;
                float _e176 = flut_mc(_e170, cos_o_1, _e169.theta_cone, (_e169.sigma * _e169.sigma) + blur2_);
                float _e177 = kept_mean;
                kept_mean = _e177 + ((((_e169.n[0] + _e169.n[1]) + _e169.n[2]) * 0.33333334) * _e176);
                v_2 = _e169.n * _e176;
            }
            metal::float3 _e194 = v_2;
            out.lobes.inner[lobe] = _e194;
            metal::float3 _e196 = out.total;
            metal::float3 _e197 = v_2;
            out.total = _e196 + _e197;
        }
    }
    metal::float3 _e203 = dropped;
    out.isotropic = _e203 * FLUT_INV_4PI;
    metal::float3 _e207 = out.total;
    metal::float3 _e209 = out.isotropic;
    out.total = _e207 + _e209;
    float _e211 = kept_mean;
    float _e213 = dropped.x;
    float _e215 = dropped.y;
    float _e218 = dropped.z;
    float num = _e211 + ((((_e213 + _e215) + _e218) / 3.0) * FLUT_INV_4PI);
    float _e225 = total_weight;
    if (_e225 > 0.0) {
        float _e229 = total_weight;
        out.pdf = num / _e229;
    }
    FlutEval _e231 = out;
    return _e231;
}

metal::float3 flut_angles(
    metal::float3 u_in,
    metal::float3 wi,
    metal::float3 wo
) {
    bool local_3 = {};
    bool local_4 = {};
    bool local_5 = {};
    bool local_6 = {};
    bool local_7 = {};
    float nu = metal::length(u_in);
    float ni = metal::length(wi);
    float no = metal::length(wo);
    if (nu > 0.0) {
        local_3 = ni > 0.0;
    } else {
        local_3 = false;
    }
    bool _e13 = local_3;
    if (_e13) {
        local_4 = no > 0.0;
    } else {
        local_4 = false;
    }
    bool _e19 = local_4;
    if (_e19) {
        bool _e22 = flut_is_finite(nu);
        local_5 = _e22;
    } else {
        local_5 = false;
    }
    bool _e24 = local_5;
    if (_e24) {
        bool _e27 = flut_is_finite(ni);
        local_6 = _e27;
    } else {
        local_6 = false;
    }
    bool _e29 = local_6;
    if (_e29) {
        bool _e32 = flut_is_finite(no);
        local_7 = _e32;
    } else {
        local_7 = false;
    }
    bool _e34 = local_7;
    if (!(_e34)) {
        return metal::float3(as_type<float>(2143289344u), 0.0, 0.0);
    }
    metal::float3 u_1 = u_in / metal::float3(nu);
    float sin_i = metal::clamp(metal::dot(u_1, wi) / ni, -1.0, 1.0);
    float sin_o = metal::clamp(metal::dot(u_1, wo) / no, -1.0, 1.0);
    metal::float3 pi = wi - (u_1 * (sin_i * ni));
    metal::float3 po = wo - (u_1 * (sin_o * no));
    float phi_2 = metal::atan2(metal::dot(metal::cross(pi, po), u_1), metal::dot(pi, po));
    return metal::float3(metal::asin(sin_i), metal::asin(sin_o), phi_2);
}

FlutEval flut_eval_world(
    metal::float3 u,
    metal::float3 wi_1,
    metal::float3 wo_1,
    metal::float3 params_2,
    FlutLod lod_1,
    constant FlutMaterial& flut_material,
    metal::texture2d_array<float, metal::access::sample> flut_table,
    metal::texture2d_array<float, metal::access::sample> flut_sigma,
    metal::texture2d_array<float, metal::access::sample> flut_albedo
) {
    metal::float3 _e5 = flut_angles(u, wi_1, wo_1);
    FlutEval _e9 = flut_eval(_e5.x, _e5.y, _e5.z, params_2, lod_1, flut_material, flut_table, flut_sigma, flut_albedo);
    return _e9;
}

struct flut_eval_allInput {
};
[[max_total_threads_per_threadgroup(64)]] kernel void flut_eval_all(
  metal::uint3 id [[thread_position_in_grid]]
, constant FlutMaterial& flut_material [[user(fake0)]]
, metal::texture2d_array<float, metal::access::sample> flut_table [[user(fake0)]]
, metal::texture2d_array<float, metal::access::sample> flut_sigma [[user(fake0)]]
, metal::texture2d_array<float, metal::access::sample> flut_albedo [[user(fake0)]]
, constant FlutHarness& flut_harness [[user(fake0)]]
, device type_12 const& flut_points [[user(fake0)]]
, device type_13& flut_results [[user(fake0)]]
, constant _mslBufferSizes& _buffer_sizes [[user(fake0)]]
) {
    uint l = 0u;
    uint _e4 = flut_harness.count;
    if (id.x >= _e4) {
        return;
    }
    FlutPoint p = flut_points[id.x];
    uint _e17 = flut_harness.lobe_mask;
    float _e20 = flut_harness.blur;
    FlutEval _e22 = flut_eval(p.theta_i, p.theta_o, p.phi, p.params.xyz, FlutLod {_e17, _e20}, flut_material, flut_table, flut_sigma, flut_albedo);
    uint o = 6u * id.x;
    uint2 loop_bound_7 = uint2(4294967295u);
    bool loop_init_7 = true;
    while(true) {
        if (metal::all(loop_bound_7 == uint2(0u))) { break; }
        loop_bound_7 -= uint2(loop_bound_7.y == 0u, 1u);
        if (!loop_init_7) {
            uint _e41 = l;
            l = _e41 + 1u;
        }
        loop_init_7 = false;
        uint _e28 = l;
        if (_e28 < 4u) {
        } else {
            break;
        }
        {
            uint _e32 = l;
            uint _e36 = l;
            flut_results[o + _e32] = metal::float4(_e22.lobes.inner[_e36], 0.0);
        }
    }
    flut_results[o + 4u] = metal::float4(_e22.isotropic, 0.0);
    flut_results[o + 5u] = metal::float4(_e22.total, _e22.pdf);
    return;
}


struct flut_eval_totalInput {
};
[[max_total_threads_per_threadgroup(64)]] kernel void flut_eval_total(
  metal::uint3 id_1 [[thread_position_in_grid]]
, constant FlutMaterial& flut_material [[user(fake0)]]
, metal::texture2d_array<float, metal::access::sample> flut_table [[user(fake0)]]
, metal::texture2d_array<float, metal::access::sample> flut_sigma [[user(fake0)]]
, metal::texture2d_array<float, metal::access::sample> flut_albedo [[user(fake0)]]
, constant FlutHarness& flut_harness [[user(fake0)]]
, device type_12 const& flut_points [[user(fake0)]]
, device type_13& flut_results [[user(fake0)]]
, constant _mslBufferSizes& _buffer_sizes [[user(fake0)]]
) {
    uint _e4 = flut_harness.count;
    if (id_1.x >= _e4) {
        return;
    }
    FlutPoint p_1 = flut_points[id_1.x];
    uint _e17 = flut_harness.lobe_mask;
    float _e20 = flut_harness.blur;
    FlutEval _e22 = flut_eval(p_1.theta_i, p_1.theta_o, p_1.phi, p_1.params.xyz, FlutLod {_e17, _e20}, flut_material, flut_table, flut_sigma, flut_albedo);
    flut_results[id_1.x] = metal::float4(_e22.total, _e22.pdf);
    return;
}
