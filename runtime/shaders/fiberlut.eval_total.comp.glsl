// Generated from fiberlut.wgsl by naga 30.0.2 (Vulkan GLSL 4.50, entry point flut_eval_total); do not edit.
// Regenerate: cargo run -p fiberlut-wgpu --example gen_shaders (docs/engines.md).
#version 450 core
#extension GL_EXT_samplerless_texture_functions : require
#extension GL_ARB_compute_shader : require
#extension GL_ARB_shader_storage_buffer_object : require
layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

struct FlutAxis {
    float x0_;
    float scale;
    float lo;
    float hi;
    uint nodes;
    uint warp;
    float step_;
    uint reserved0_;
};
struct FlutMaterial {
    FlutAxis params[3];
    FlutAxis theta_i;
    FlutAxis theta_o;
    FlutAxis phi;
    uvec4 slot_lobe;
    uint n_params;
    uint n_slots;
    uint representation;
    uint mirror;
    uint param_nodes;
    uint table_grey;
    uint grey;
    uint reserved2_;
    uvec4 reserved3_;
};
struct FlutLod {
    uint lobe_mask;
    float blur;
};
struct FlutEval {
    vec3 lobes[4];
    vec3 isotropic;
    vec3 total;
    float pdf;
};
struct FlutCell {
    uint i;
    float t;
};
struct FlutCorners {
    uint n;
    float w[16];
    uint param[16];
    uint theta_i[16];
};
struct FlutRecord {
    vec3 n;
    float theta_cone;
    float sigma;
};
struct FlutSample {
    float theta_o;
    float phi;
    uint lobe;
    bool valid;
    float pdf;
    vec3 value;
    vec3 weight;
};
struct FlutDist {
    uint kind;
    uint layer;
    uint row;
    float t;
    uint n;
    float h;
};
struct FlutMixture {
    float w[65];
    uint id[65];
};
struct FlutWorldSample {
    vec3 wo;
    FlutSample sample_;
};
struct FlutPoint {
    float theta_i;
    float theta_o;
    float phi;
    float reserved;
    vec4 params;
};
struct FlutHarness {
    uint lobe_mask;
    float blur;
    uint count;
    uint reserved;
};
const float FLUT_PI = 3.1415927;
const float FLUT_HALF_PI = 1.5707964;
const float FLUT_INV_4PI = 0.07957747;
const float FLUT_V_MIN = 1e-10;
const float FLUT_V_MAX = 1000000000000.0;
const float FLUT_U_LO = 5.9604645e-8;
const float FLUT_U_HI = 0.99999994;

layout(std140, set = 0, binding = 0) uniform FlutMaterial_block_0Compute { FlutMaterial _group_0_binding_0_cs; };

layout(set = 0, binding = 1) uniform texture2DArray _group_0_binding_1_cs;

layout(set = 0, binding = 2) uniform texture2DArray _group_0_binding_2_cs;

layout(set = 0, binding = 3) uniform texture2DArray _group_0_binding_3_cs;

layout(std140, set = 1, binding = 0) uniform FlutHarness_block_1Compute { FlutHarness _group_1_binding_0_cs; };

layout(std430, set = 1, binding = 1) readonly buffer type_15_block_2Compute { FlutPoint _group_1_binding_1_cs[]; };

layout(std430, set = 1, binding = 2) buffer type_16_block_3Compute { vec4 _group_1_binding_2_cs[]; };


bool flut_is_finite(float x) {
    return ((floatBitsToUint(x) & 2139095040u) != 2139095040u);
}

bool flut_is_nan(float x_1) {
    return ((floatBitsToUint(x_1) & 2147483647u) > 2139095040u);
}

float flut_clamp(float x_2, float lo, float hi) {
    bool _e3 = flut_is_nan(x_2);
    if (_e3) {
        return lo;
    }
    return min(max(x_2, lo), hi);
}

float flut_sin(float x_3) {
    float x2_ = (x_3 * x_3);
    return (x_3 * (1.0 + (x2_ * (-0.16666667 + (x2_ * (0.008333334 + (x2_ * (-0.0001984127 + (x2_ * (2.7557319e-6 + (x2_ * -2.5052108e-8)))))))))));
}

float flut_cos(float x_4) {
    float x2_1 = (x_4 * x_4);
    return (1.0 + (x2_1 * (-0.5 + (x2_1 * (0.041666668 + (x2_1 * (-0.0013888889 + (x2_1 * (2.4801588e-5 + (x2_1 * (-2.755732e-7 + (x2_1 * 2.0876756e-9))))))))))));
}

float flut_exp(float x_in) {
    float x_5 = 0.0;
    bool in_range = (x_in > -87.3);
    x_5 = min(x_in, 88.0);
    if (!(in_range)) {
        x_5 = 0.0;
    }
    float _e11 = x_5;
    float nf = roundEven((_e11 * 1.442695));
    float _e14 = x_5;
    float r_1 = ((_e14 - (nf * 0.69314575)) - (nf * 1.4286068e-6));
    float p = (1.0 + (r_1 * (1.0 + (r_1 * (0.5 + (r_1 * (0.16666667 + (r_1 * (0.041666668 + (r_1 * (0.008333334 + (r_1 * (0.0013888889 + (r_1 * 0.0001984127))))))))))))));
    float scale = uintBitsToFloat((uint((int(nf) + 127)) << 23u));
    if (in_range) {
        return (p * scale);
    }
    return 0.0;
}

float flut_one_minus_exp_neg(float x_6) {
    if ((x_6 < 0.35)) {
        return (x_6 * (1.0 - (x_6 * (0.5 - (x_6 * (0.16666667 - (x_6 * (0.041666668 - (x_6 * (0.008333334 - (x_6 * (0.0013888889 - (x_6 * (0.0001984127 - (x_6 * 2.4801588e-5)))))))))))))));
    }
    float _e27 = flut_exp(-(x_6));
    return (1.0 - _e27);
}

float flut_asin_small(float x_7) {
    float z = (x_7 * x_7);
    return (x_7 * (1.0 + (z * (0.16666667 + (z * (0.075 + (z * (0.04464286 + (z * (0.030381944 + (z * (0.022372158 + (z * (0.017352764 + (z * (0.013964844 + (z * (0.011551801 + (z * (0.009761609 + (z * 0.008390335)))))))))))))))))))));
}

float flut_asin(float x_in_1) {
    float _e3 = flut_clamp(x_in_1, -1.0, 1.0);
    float a_3 = abs(_e3);
    if ((a_3 <= 0.5)) {
        float _e7 = flut_asin_small(_e3);
        return _e7;
    }
    float _e14 = flut_asin_small(sqrt((0.5 * (1.0 - a_3))));
    float r_2 = (FLUT_HALF_PI - (2.0 * _e14));
    return ((_e3 < 0.0) ? -(r_2) : r_2);
}

float flut_wrap_angle(float x_8) {
    bool local = false;
    if ((x_8 > -3.1415927)) {
        local = (x_8 <= FLUT_PI);
    } else {
        local = false;
    }
    bool _e8 = local;
    if (_e8) {
        return x_8;
    }
    float y = ((x_8 + FLUT_PI) - (6.2831855 * floor(((x_8 + FLUT_PI) / 6.2831855))));
    float w_2 = (y - FLUT_PI);
    return ((w_2 <= -3.1415927) ? (w_2 + 6.2831855) : w_2);
}

float flut_i0_minus_one_small(float x_9) {
    float t_2 = (x_9 / 3.75);
    float t2_ = (t_2 * t_2);
    return (t2_ * (3.5156229 + (t2_ * (3.0899425 + (t2_ * (1.2067492 + (t2_ * (0.2659732 + (t2_ * (0.0360768 + (t2_ * 0.0045813)))))))))));
}

float flut_sqrt_x_i0e_large(float x_10) {
    float t_3 = (3.75 / x_10);
    return (0.3989423 + (t_3 * (0.01328592 + (t_3 * (0.00225319 + (t_3 * (-0.00157565 + (t_3 * (0.00916281 + (t_3 * (-0.02057706 + (t_3 * (0.02635537 + (t_3 * (-0.01647633 + (t_3 * 0.00392377))))))))))))))));
}

float flut_mc(float theta_o, float cos_o, float theta_c, float v) {
    float norm = 0.0;
    float _e6 = flut_clamp(v, FLUT_V_MIN, FLUT_V_MAX);
    float k_9 = (1.0 / _e6);
    float _e12 = flut_sin(((theta_o - theta_c) * 0.5));
    float _e13 = flut_cos(theta_c);
    float a_4 = ((k_9 * max(_e13, 0.0)) * cos_o);
    norm = k_9;
    if ((k_9 <= 9.0)) {
        float _e23 = flut_one_minus_exp_neg((2.0 * k_9));
        norm = (k_9 / _e23);
    }
    float e_1 = (((-2.0 * k_9) * _e12) * _e12);
    if ((a_4 <= 3.75)) {
        float _e31 = norm;
        float _e33 = flut_exp((e_1 - a_4));
        float _e35 = flut_i0_minus_one_small(a_4);
        return ((_e31 * _e33) * (1.0 + _e35));
    }
    float _e39 = norm;
    float _e40 = flut_exp(e_1);
    float _e42 = flut_sqrt_x_i0e_large(a_4);
    return (((_e39 * _e40) * _e42) / sqrt(a_4));
}

FlutCell flut_locate_x(FlutAxis g, float x_11) {
    if ((g.nodes < 2u)) {
        return FlutCell(0u, 0.0);
    }
    float s_5 = clamp(((x_11 - g.x0_) * g.scale), 0.0, float((g.nodes - 1u)));
    uint i_4 = min(uint(s_5), (g.nodes - 2u));
    return FlutCell(i_4, clamp((s_5 - float(i_4)), 0.0, 1.0));
}

FlutCell flut_locate(FlutAxis g_1, float v_1) {
    float x_12 = 0.0;
    float _e4 = flut_clamp(v_1, g_1.lo, g_1.hi);
    x_12 = _e4;
    if ((g_1.warp == 1u)) {
        float _e9 = flut_sin(_e4);
        x_12 = _e9;
    }
    float _e10 = x_12;
    FlutCell _e11 = flut_locate_x(g_1, _e10);
    return _e11;
}

FlutCorners flut_corners(vec3 params, float theta_i) {
    FlutCorners c = FlutCorners(0u, float[16](0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), uint[16](0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u), uint[16](0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u));
    uint a = 0u;
    uint k = 0u;
    uint k_1 = 0u;
    c.n = 1u;
    c.w[0] = 1.0;
    c.param[0] = 0u;
    c.theta_i[0] = 0u;
    bool loop_init = true;
    while(true) {
        if (!loop_init) {
            uint _e84 = a;
            a = (_e84 + 1u);
        }
        loop_init = false;
        uint _e16 = a;
        uint _e19 = _group_0_binding_0_cs.n_params;
        if ((_e16 < _e19)) {
        } else {
            break;
        }
        {
            uint _e23 = a;
            FlutAxis g_2 = _group_0_binding_0_cs.params[_e23];
            if ((g_2.nodes < 2u)) {
                continue;
            }
            uint _e29 = a;
            FlutCell _e31 = flut_locate(g_2, params[_e29]);
            uint m_1 = c.n;
            k = 0u;
            bool loop_init_1 = true;
            while(true) {
                if (!loop_init_1) {
                    uint _e78 = k;
                    k = (_e78 + 1u);
                }
                loop_init_1 = false;
                uint _e36 = k;
                if ((_e36 < m_1)) {
                } else {
                    break;
                }
                {
                    uint _e39 = k;
                    uint _e41 = c.param[_e39];
                    uint base = ((_e41 * g_2.nodes) + _e31.i);
                    uint _e47 = k;
                    float w_3 = c.w[_e47];
                    uint _e51 = k;
                    c.param[_e51] = base;
                    uint _e54 = k;
                    c.w[_e54] = (w_3 * (1.0 - _e31.t));
                    uint _e61 = k;
                    c.param[(m_1 + _e61)] = (base + 1u);
                    uint _e67 = k;
                    c.w[(m_1 + _e67)] = (w_3 * _e31.t);
                    uint _e73 = k;
                    c.theta_i[(m_1 + _e73)] = 0u;
                }
            }
            c.n = (2u * m_1);
        }
    }
    FlutAxis _e88 = _group_0_binding_0_cs.theta_i;
    FlutCell _e89 = flut_locate(_e88, theta_i);
    uint m_2 = c.n;
    bool loop_init_2 = true;
    while(true) {
        if (!loop_init_2) {
            uint _e133 = k_1;
            k_1 = (_e133 + 1u);
        }
        loop_init_2 = false;
        uint _e94 = k_1;
        if ((_e94 < m_2)) {
        } else {
            break;
        }
        {
            uint _e97 = k_1;
            float w_4 = c.w[_e97];
            uint _e101 = k_1;
            c.theta_i[_e101] = _e89.i;
            uint _e105 = k_1;
            c.w[_e105] = (w_4 * (1.0 - _e89.t));
            uint _e112 = k_1;
            uint _e116 = k_1;
            uint _e118 = c.param[_e116];
            c.param[(m_2 + _e112)] = _e118;
            uint _e120 = k_1;
            c.theta_i[(m_2 + _e120)] = (_e89.i + 1u);
            uint _e127 = k_1;
            c.w[(m_2 + _e127)] = (w_4 * _e89.t);
        }
    }
    c.n = (2u * m_2);
    FlutCorners _e138 = c;
    return _e138;
}

FlutRecord flut_lobe_record(uint slot, FlutCorners c_1, FlutCell phi, float theta_i_1) {
    vec4 acc = vec4(0.0);
    float sig = 0.0;
    uint k_2 = 0u;
    bool loop_init_3 = true;
    while(true) {
        if (!loop_init_3) {
            uint _e73 = k_2;
            k_2 = (_e73 + 1u);
        }
        loop_init_3 = false;
        uint _e11 = k_2;
        if ((_e11 < c_1.n)) {
        } else {
            break;
        }
        {
            uint _e15 = k_2;
            float w_5 = c_1.w[_e15];
            if ((w_5 == 0.0)) {
                continue;
            }
            uint _e21 = _group_0_binding_0_cs.param_nodes;
            uint _e24 = k_2;
            uint layer = ((slot * _e21) + c_1.param[_e24]);
            uint _e28 = k_2;
            uint y_1 = c_1.theta_i[_e28];
            float w0_ = (w_5 * (1.0 - phi.t));
            float w1_ = (w_5 * phi.t);
            vec4 a0_ = texelFetch(_group_0_binding_1_cs, ivec3(uvec2(phi.i, y_1), layer), 0);
            vec4 a1_ = texelFetch(_group_0_binding_1_cs, ivec3(uvec2((phi.i + 1u), y_1), layer), 0);
            vec4 _e48 = acc;
            acc = (_e48 + ((w0_ * a0_) + (w1_ * a1_)));
            vec4 _e57 = texelFetch(_group_0_binding_2_cs, ivec3(uvec2(phi.i, y_1), layer), 0);
            float s0_ = _e57.x;
            vec4 _e65 = texelFetch(_group_0_binding_2_cs, ivec3(uvec2((phi.i + 1u), y_1), layer), 0);
            float s1_ = _e65.x;
            float _e67 = sig;
            sig = (_e67 + ((w0_ * s0_) + (w1_ * s1_)));
        }
    }
    vec4 _e75 = acc;
    float _e78 = acc.w;
    float _e83 = sig;
    return FlutRecord(_e75.xyz, clamp((_e78 - theta_i_1), -1.5707964, FLUT_HALF_PI), _e83);
}

vec3 flut_dense_value(uint slot_1, FlutCorners c_2, FlutCell x_13, FlutCell phi_1) {
    vec3 r = vec3(0.0);
    uint k_3 = 0u;
    float w00_ = ((1.0 - x_13.t) * (1.0 - phi_1.t));
    float w01_ = ((1.0 - x_13.t) * phi_1.t);
    float w10_ = (x_13.t * (1.0 - phi_1.t));
    float w11_ = (x_13.t * phi_1.t);
    bool loop_init_4 = true;
    while(true) {
        if (!loop_init_4) {
            uint _e101 = k_3;
            k_3 = (_e101 + 1u);
        }
        loop_init_4 = false;
        uint _e29 = k_3;
        if ((_e29 < c_2.n)) {
        } else {
            break;
        }
        {
            uint _e33 = k_3;
            float w_6 = c_2.w[_e33];
            if ((w_6 == 0.0)) {
                continue;
            }
            uint _e39 = _group_0_binding_0_cs.param_nodes;
            uint _e42 = k_3;
            uint _e48 = _group_0_binding_0_cs.theta_i.nodes;
            uint _e51 = k_3;
            uint layer_1 = ((((slot_1 * _e39) + c_2.param[_e42]) * _e48) + c_2.theta_i[_e51]);
            vec4 _e59 = texelFetch(_group_0_binding_1_cs, ivec3(uvec2(phi_1.i, x_13.i), layer_1), 0);
            vec3 a_5 = _e59.xyz;
            vec4 _e68 = texelFetch(_group_0_binding_1_cs, ivec3(uvec2((phi_1.i + 1u), x_13.i), layer_1), 0);
            vec3 b_1 = _e68.xyz;
            vec4 _e77 = texelFetch(_group_0_binding_1_cs, ivec3(uvec2(phi_1.i, (x_13.i + 1u)), layer_1), 0);
            vec3 d_5 = _e77.xyz;
            vec4 _e88 = texelFetch(_group_0_binding_1_cs, ivec3(uvec2((phi_1.i + 1u), (x_13.i + 1u)), layer_1), 0);
            vec3 e_2 = _e88.xyz;
            vec3 _e90 = r;
            r = (_e90 + (w_6 * ((((w00_ * a_5) + (w01_ * b_1)) + (w10_ * d_5)) + (w11_ * e_2))));
        }
    }
    uint _e105 = _group_0_binding_0_cs.table_grey;
    if ((_e105 != 0u)) {
        vec3 _e108 = r;
        return _e108.xxx;
    }
    vec3 _e110 = r;
    return _e110;
}

FlutEval flut_eval(float theta_i_in, float theta_o_in, float phi_in, vec3 params_1, FlutLod lod) {
    FlutEval out_ = FlutEval(vec3[4](vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0)), vec3(0.0), vec3(0.0), 0.0);
    bool local_1 = false;
    bool local_2 = false;
    float ti = 0.0;
    float to = 0.0;
    bool local_3 = false;
    FlutCell x_14 = FlutCell(0u, 0.0);
    vec3 dropped = vec3(0.0);
    float kept_mean = 0.0;
    float total_weight = 0.0;
    uint s = 0u;
    vec3 albedo = vec3(0.0);
    float weight = 0.0;
    uint k_4 = 0u;
    vec3 v_2 = vec3(0.0);
    bool _e6 = flut_is_finite(theta_i_in);
    if (_e6) {
        bool _e9 = flut_is_finite(theta_o_in);
        local_1 = _e9;
    } else {
        local_1 = false;
    }
    bool _e11 = local_1;
    if (_e11) {
        bool _e14 = flut_is_finite(phi_in);
        local_2 = _e14;
    } else {
        local_2 = false;
    }
    bool _e16 = local_2;
    if (!(_e16)) {
        FlutEval _e18 = out_;
        return _e18;
    }
    ti = clamp(theta_i_in, -1.5707964, FLUT_HALF_PI);
    to = clamp(theta_o_in, -1.5707964, FLUT_HALF_PI);
    uint _e29 = _group_0_binding_0_cs.mirror;
    if ((_e29 != 0u)) {
        float _e34 = ti;
        local_3 = (_e34 < 0.0);
    } else {
        local_3 = false;
    }
    bool _e38 = local_3;
    if (_e38) {
        float _e39 = ti;
        ti = -(_e39);
        float _e41 = to;
        to = -(_e41);
    }
    float _e43 = ti;
    FlutCorners _e44 = flut_corners(params_1, _e43);
    FlutAxis _e47 = _group_0_binding_0_cs.phi;
    float _e48 = flut_wrap_angle(phi_in);
    FlutCell _e50 = flut_locate(_e47, abs(_e48));
    uint _e53 = _group_0_binding_0_cs.representation;
    bool dense = (_e53 == 1u);
    if (dense) {
        FlutAxis _e62 = _group_0_binding_0_cs.theta_o;
        float _e63 = to;
        float _e64 = flut_sin(_e63);
        FlutCell _e65 = flut_locate_x(_e62, _e64);
        x_14 = _e65;
    }
    float _e69 = flut_clamp(lod.blur, 0.0, 1000.0);
    float blur2_ = (_e69 * _e69);
    float _e71 = to;
    float _e72 = flut_cos(_e71);
    float cos_o_1 = max(_e72, 0.0);
    bool loop_init_5 = true;
    while(true) {
        if (!loop_init_5) {
            uint _e200 = s;
            s = (_e200 + 1u);
        }
        loop_init_5 = false;
        uint _e84 = s;
        uint _e87 = _group_0_binding_0_cs.n_slots;
        if ((_e84 < _e87)) {
        } else {
            break;
        }
        {
            uint _e91 = s;
            uint lobe = _group_0_binding_0_cs.slot_lobe[_e91];
            albedo = vec3(0.0);
            weight = 0.0;
            k_4 = 0u;
            bool loop_init_6 = true;
            while(true) {
                if (!loop_init_6) {
                    uint _e136 = k_4;
                    k_4 = (_e136 + 1u);
                }
                loop_init_6 = false;
                uint _e101 = k_4;
                if ((_e101 < _e44.n)) {
                } else {
                    break;
                }
                {
                    uint _e106 = k_4;
                    uint _e110 = s;
                    uint _e113 = _group_0_binding_0_cs.param_nodes;
                    uint _e116 = k_4;
                    vec4 a_6 = texelFetch(_group_0_binding_3_cs, ivec3(uvec2(_e44.theta_i[_e106], 0u), ((_e110 * _e113) + _e44.param[_e116])), 0);
                    vec3 _e121 = albedo;
                    uint _e124 = k_4;
                    albedo = (_e121 + (a_6.xyz * _e44.w[_e124]));
                    float _e128 = weight;
                    uint _e131 = k_4;
                    weight = (_e128 + (a_6.w * _e44.w[_e131]));
                }
            }
            float _e138 = total_weight;
            float _e139 = weight;
            total_weight = (_e138 + _e139);
            if (((lod.lobe_mask & (1u << lobe)) == 0u)) {
                vec3 _e147 = dropped;
                vec3 _e148 = albedo;
                dropped = (_e147 + _e148);
                continue;
            }
            v_2 = vec3(0.0);
            if (dense) {
                uint _e152 = s;
                FlutCell _e153 = x_14;
                vec3 _e154 = flut_dense_value(_e152, _e44, _e153, _e50);
                v_2 = _e154;
                float _e155 = kept_mean;
                float _e157 = v_2.x;
                float _e159 = v_2.y;
                float _e162 = v_2.z;
                kept_mean = (_e155 + (((_e157 + _e159) + _e162) / 3.0));
            } else {
                uint _e167 = s;
                float _e168 = ti;
                FlutRecord _e169 = flut_lobe_record(_e167, _e44, _e50, _e168);
                float _e170 = to;
                float _e176 = flut_mc(_e170, cos_o_1, _e169.theta_cone, ((_e169.sigma * _e169.sigma) + blur2_));
                float _e177 = kept_mean;
                kept_mean = (_e177 + ((((_e169.n.x + _e169.n.y) + _e169.n.z) * 0.33333334) * _e176));
                v_2 = (_e169.n * _e176);
            }
            vec3 _e194 = v_2;
            out_.lobes[lobe] = _e194;
            vec3 _e196 = out_.total;
            vec3 _e197 = v_2;
            out_.total = (_e196 + _e197);
        }
    }
    vec3 _e203 = dropped;
    out_.isotropic = (_e203 * FLUT_INV_4PI);
    vec3 _e207 = out_.total;
    vec3 _e209 = out_.isotropic;
    out_.total = (_e207 + _e209);
    float _e211 = kept_mean;
    float _e213 = dropped.x;
    float _e215 = dropped.y;
    float _e218 = dropped.z;
    float num = (_e211 + ((((_e213 + _e215) + _e218) / 3.0) * FLUT_INV_4PI));
    float _e225 = total_weight;
    if ((_e225 > 0.0)) {
        float _e229 = total_weight;
        out_.pdf = (num / _e229);
    }
    FlutEval _e231 = out_;
    return _e231;
}

vec3 flut_angles(vec3 u_in, vec3 wi, vec3 wo) {
    bool local_4 = false;
    bool local_5 = false;
    bool local_6 = false;
    bool local_7 = false;
    bool local_8 = false;
    float nu = length(u_in);
    float ni = length(wi);
    float no = length(wo);
    if ((nu > 0.0)) {
        local_4 = (ni > 0.0);
    } else {
        local_4 = false;
    }
    bool _e13 = local_4;
    if (_e13) {
        local_5 = (no > 0.0);
    } else {
        local_5 = false;
    }
    bool _e19 = local_5;
    if (_e19) {
        bool _e22 = flut_is_finite(nu);
        local_6 = _e22;
    } else {
        local_6 = false;
    }
    bool _e24 = local_6;
    if (_e24) {
        bool _e27 = flut_is_finite(ni);
        local_7 = _e27;
    } else {
        local_7 = false;
    }
    bool _e29 = local_7;
    if (_e29) {
        bool _e32 = flut_is_finite(no);
        local_8 = _e32;
    } else {
        local_8 = false;
    }
    bool _e34 = local_8;
    if (!(_e34)) {
        return vec3(uintBitsToFloat(2143289344u), 0.0, 0.0);
    }
    vec3 u_4 = (u_in / vec3(nu));
    float sin_i = clamp((dot(u_4, wi) / ni), -1.0, 1.0);
    float sin_o = clamp((dot(u_4, wo) / no), -1.0, 1.0);
    vec3 pi = (wi - (u_4 * (sin_i * ni)));
    vec3 po = (wo - (u_4 * (sin_o * no)));
    float phi_4 = atan(dot(cross(pi, po), u_4), dot(pi, po));
    float _e63 = flut_asin(sin_i);
    float _e64 = flut_asin(sin_o);
    return vec3(_e63, _e64, phi_4);
}

FlutEval flut_eval_world(vec3 u, vec3 wi_1, vec3 wo_1, vec3 params_2, FlutLod lod_1) {
    vec3 _e5 = flut_angles(u, wi_1, wo_1);
    FlutEval _e9 = flut_eval(_e5.x, _e5.y, _e5.z, params_2, lod_1);
    return _e9;
}

float flut_pdf(float theta_i_2, float theta_o_1, float phi_2, vec3 params_3, FlutLod lod_2) {
    FlutEval _e5 = flut_eval(theta_i_2, theta_o_1, phi_2, params_3, lod_2);
    return _e5.pdf;
}

float flut_mean(vec4 t) {
    bool local_9 = false;
    uint _e3 = _group_0_binding_0_cs.grey;
    if (!((_e3 != 0u))) {
        uint _e11 = _group_0_binding_0_cs.table_grey;
        local_9 = (_e11 != 0u);
    } else {
        local_9 = true;
    }
    bool _e15 = local_9;
    if (_e15) {
        return t.x;
    }
    return (((t.x + t.y) + t.z) * 0.33333334);
}

float flut_linear_sample(float a_1, float b, float u_2) {
    bool local_11 = false;
    if (!((a_1 == b))) {
        local_11 = !(((a_1 + b) > 0.0));
    } else {
        local_11 = true;
    }
    bool _e12 = local_11;
    if (_e12) {
        return u_2;
    }
    float d_6 = (a_1 + sqrt(max((((a_1 * a_1) * (1.0 - u_2)) + ((b * b) * u_2)), 0.0)));
    if (!((d_6 > 0.0))) {
        return u_2;
    }
    float _e32 = flut_clamp(((u_2 * (a_1 + b)) / d_6), 0.0, 1.0);
    return _e32;
}

float flut_log1p_small(float x_15) {
    float z_1 = (x_15 / (2.0 + x_15));
    float z2_ = (z_1 * z_1);
    return ((2.0 * z_1) * (1.0 + (z2_ * (0.33333334 + (z2_ * (0.2 + (z2_ * (0.14285715 + (z2_ * (0.11111111 + (z2_ * (0.09090909 + (z2_ * (0.07692308 + (z2_ * (0.06666667 + (z2_ * (0.05882353 + (z2_ * 0.05263158)))))))))))))))))));
}

float flut_log1p(float x_16) {
    int e = 0;
    float m = 0.0;
    if ((abs(x_16) <= 0.5)) {
        float _e4 = flut_log1p_small(x_16);
        return _e4;
    }
    float y_2 = (1.0 + x_16);
    if (!((y_2 > 0.0))) {
        return uintBitsToFloat(4286578688u);
    }
    uint bits = floatBitsToUint(y_2);
    e = (int(((bits >> 23u) & 255u)) - 127);
    m = uintBitsToFloat(((bits & 8388607u) | 1065353216u));
    float _e27 = m;
    if ((_e27 > 1.4142135)) {
        float _e30 = m;
        m = (_e30 * 0.5);
        int _e33 = e;
        e = (_e33 + 1);
    }
    int _e36 = e;
    float _e40 = m;
    float _e43 = flut_log1p_small((_e40 - 1.0));
    return ((float(_e36) * 0.6931472) + _e43);
}

float flut_sample_cone(float theta_c_in, float v_in, float u1_in, float u2_) {
    float d_4 = 0.0;
    float sign_ = -1.0;
    float _e6 = flut_clamp(v_in, FLUT_V_MIN, FLUT_V_MAX);
    float _e9 = flut_clamp(u1_in, 0.0, 1.0);
    float _e15 = flut_one_minus_exp_neg((2.0 / _e6));
    float _e17 = flut_log1p((-((1.0 - _e9)) * _e15));
    float _e22 = flut_clamp((-(_e6) * _e17), 0.0, 2.0);
    float sin_psi = sqrt(max((_e22 * (2.0 - _e22)), 0.0));
    float _e31 = flut_clamp(theta_c_in, -1.5707964, FLUT_HALF_PI);
    float _e32 = flut_sin(_e31);
    float _e33 = flut_cos(_e31);
    float _e38 = flut_clamp(u2_, 0.0, 1.0);
    float _e41 = flut_sin((FLUT_HALF_PI - (FLUT_PI * _e38)));
    float t_4 = ((sin_psi * _e41) * max(_e33, 0.0));
    float _e50 = flut_sin((0.7853982 - (0.5 * _e31)));
    float _e55 = flut_sin((0.7853982 + (0.5 * _e31)));
    float to_north = ((((2.0 * _e50) * _e50) + (_e22 * _e32)) - t_4);
    float to_south = ((((2.0 * _e55) * _e55) - (_e22 * _e32)) + t_4);
    d_4 = to_south;
    if ((to_north <= to_south)) {
        d_4 = to_north;
        sign_ = 1.0;
    }
    float _e73 = d_4;
    float _e76 = flut_clamp(_e73, 0.0, 1.0);
    float half_ = sqrt(max((0.5 * _e76), 0.0));
    float _e82 = sign_;
    float _e84 = flut_asin(half_);
    return (_e82 * (FLUT_HALF_PI - (2.0 * _e84)));
}

uint flut_node_layer(uint s_1, FlutCorners c_3, uint k_5) {
    uint _e5 = _group_0_binding_0_cs.param_nodes;
    uint layer_2 = ((s_1 * _e5) + c_3.param[k_5]);
    uint _e12 = _group_0_binding_0_cs.representation;
    if ((_e12 == 1u)) {
        uint _e18 = _group_0_binding_0_cs.theta_i.nodes;
        return ((layer_2 * _e18) + c_3.theta_i[k_5]);
    }
    return layer_2;
}

float flut_node_weight(uint s_2, FlutCorners c_4, uint k_6) {
    uint _e10 = _group_0_binding_0_cs.param_nodes;
    vec4 _e16 = texelFetch(_group_0_binding_3_cs, ivec3(uvec2(c_4.theta_i[k_6], 0u), ((s_2 * _e10) + c_4.param[k_6])), 0);
    return _e16.w;
}

float flut_slot_weight(uint s_3, FlutCorners c_5) {
    float w = 0.0;
    uint k_7 = 0u;
    bool loop_init_7 = true;
    while(true) {
        if (!loop_init_7) {
            uint _e18 = k_7;
            k_7 = (_e18 + 1u);
        }
        loop_init_7 = false;
        uint _e6 = k_7;
        if ((_e6 < c_5.n)) {
        } else {
            break;
        }
        {
            float _e9 = w;
            uint _e10 = k_7;
            float _e11 = flut_node_weight(s_3, c_5, _e10);
            uint _e13 = k_7;
            w = (_e9 + (_e11 * c_5.w[_e13]));
        }
    }
    float _e20 = w;
    return _e20;
}

float flut_rescaled(float offset, float w_1) {
    float _e5 = flut_clamp((offset / w_1), FLUT_U_LO, FLUT_U_HI);
    return _e5;
}

void main() {
    uvec3 id_1 = gl_GlobalInvocationID;
    uint _e4 = _group_1_binding_0_cs.count;
    if ((id_1.x >= _e4)) {
        return;
    }
    FlutPoint p_1 = _group_1_binding_1_cs[id_1.x];
    uint _e17 = _group_1_binding_0_cs.lobe_mask;
    float _e20 = _group_1_binding_0_cs.blur;
    FlutEval _e22 = flut_eval(p_1.theta_i, p_1.theta_o, p_1.phi, p_1.params.xyz, FlutLod(_e17, _e20));
    _group_1_binding_2_cs[id_1.x] = vec4(_e22.total, _e22.pdf);
    return;
}

