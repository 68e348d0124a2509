// bench/peers/embree_rays.cpp: Embree 3's single-ray incoherent traversal on a triangle scene, the peer figure
// of issue 12's "rays/s per core". Not part of the product or its build: bench/embree_rays.py
// compiles it against Debian's libembree-dev on request and feeds it the shared Cornell box.
//
// The rays are a diffuse path tracer's, as mltedit's path tracing casts them: a jittered camera
// ray per sample, then per bounce (up to maxdepth) a shadow ray to a uniform point of the light
// (rtcOccluded1) and a cosine-distributed continuation (rtcIntersect1), no roulette; a path ends
// when it escapes or hits the light. Shading is only what choosing those rays needs, so the
// figure is an upper bound on what a renderer built on Embree would cast.
//
// Input (stdin): "W H SPP MAXDEPTH THREADS", the camera "ox oy oz  fx fy fz  ux uy uz  fov_deg"
// (position, forward, up, pbrt's fov of the shorter axis), the triangle count N, then N lines
// "light x0 y0 z0 x1 y1 z1 x2 y2 z2" (light 1 for an emitter). Output: one key=value line.
#include <embree3/rtcore.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <thread>
#include <vector>

namespace {

struct V3 {
    float x, y, z;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(V3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V3 unit(V3 a) { return a * (1.0f / std::sqrt(dot(a, a))); }

// A small counter-based generator per path: deterministic and cheap (splitmix64).
struct Rng {
    uint64_t s;
    float next() {
        uint64_t z = (s += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        z ^= z >> 31;
        return (float)(z >> 40) * (1.0f / 16777216.0f);
    }
};

struct Scene {
    std::vector<V3> p;         // 3 per triangle
    std::vector<int> light;    // per triangle
    std::vector<int> lights;   // emitting triangle indices
    RTCScene rtc = nullptr;
};

RTCRay make_ray(V3 o, V3 d, float tfar) {
    RTCRay r;
    r.org_x = o.x, r.org_y = o.y, r.org_z = o.z;
    r.dir_x = d.x, r.dir_y = d.y, r.dir_z = d.z;
    r.tnear = 1e-4f;
    r.tfar = tfar;
    r.time = 0.0f;
    r.mask = 0xffffffffu;
    r.id = 0;
    r.flags = 0;
    return r;
}

// Rays of one diffuse path from raster position (px, py).
uint64_t trace(const Scene& sc, RTCIntersectContext* ctx, V3 o, V3 d, int maxdepth, Rng* rng) {
    uint64_t rays = 0;
    for (int bounce = 0;; ++bounce) {
        RTCRayHit rh;
        rh.ray = make_ray(o, d, INFINITY);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(sc.rtc, ctx, &rh);
        ++rays;
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
        const unsigned prim = rh.hit.primID;
        if (sc.light[prim] || bounce >= maxdepth) break;
        const V3 hp = o + d * rh.ray.tfar;
        V3 n = unit(cross(sc.p[3 * prim + 1] - sc.p[3 * prim], sc.p[3 * prim + 2] - sc.p[3 * prim]));
        if (dot(n, d) > 0.0f) n = n * -1.0f;
        if (!sc.lights.empty()) { // shadow ray to a uniform point of a uniform emitter
            const int l = sc.lights[(size_t)(rng->next() * sc.lights.size()) % sc.lights.size()];
            float a = rng->next(), b = rng->next();
            if (a + b > 1.0f) a = 1.0f - a, b = 1.0f - b;
            const V3 q = sc.p[3 * l] + (sc.p[3 * l + 1] - sc.p[3 * l]) * a +
                         (sc.p[3 * l + 2] - sc.p[3 * l]) * b;
            RTCRay sr = make_ray(hp, q - hp, 0.9999f);
            rtcOccluded1(sc.rtc, ctx, &sr);
            ++rays;
        }
        // Cosine-distributed continuation about n.
        const float r = std::sqrt(rng->next()), phi = 6.2831853f * rng->next();
        const V3 t = unit(std::fabs(n.x) > 0.5f ? cross(n, V3{0, 1, 0}) : cross(n, V3{1, 0, 0}));
        const V3 s = cross(n, t);
        o = hp;
        d = t * (r * std::cos(phi)) + s * (r * std::sin(phi)) +
            n * std::sqrt(std::fmax(0.0f, 1.0f - r * r));
    }
    return rays;
}

} // namespace

int main() {
    int w, h, spp, maxdepth, threads, n;
    V3 cam, fwd, up;
    float fov;
    std::cin >> w >> h >> spp >> maxdepth >> threads;
    std::cin >> cam.x >> cam.y >> cam.z >> fwd.x >> fwd.y >> fwd.z >> up.x >> up.y >> up.z >> fov;
    std::cin >> n;
    if (!std::cin || n <= 0) {
        std::fprintf(stderr, "embree_rays: bad input\n");
        return 2;
    }
    Scene sc;
    sc.p.resize(3 * (size_t)n);
    sc.light.resize(n);
    for (int i = 0; i < n; ++i) {
        std::cin >> sc.light[i];
        for (int k = 0; k < 3; ++k)
            std::cin >> sc.p[3 * i + k].x >> sc.p[3 * i + k].y >> sc.p[3 * i + k].z;
        if (sc.light[i]) sc.lights.push_back(i);
    }
    RTCDevice dev = rtcNewDevice(threads == 1 ? "threads=1" : nullptr);
    sc.rtc = rtcNewScene(dev);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    float* vb = (float*)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                3 * sizeof(float), 3 * (size_t)n);
    unsigned* ib = (unsigned*)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0,
                                                      RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n);
    for (size_t i = 0; i < 3 * (size_t)n; ++i) {
        vb[3 * i] = sc.p[i].x, vb[3 * i + 1] = sc.p[i].y, vb[3 * i + 2] = sc.p[i].z;
        ib[i] = (unsigned)i;
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(sc.rtc, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(sc.rtc);

    const V3 f = unit(fwd), right = unit(cross(f, up)), u = cross(right, f);
    const float tan_half = std::tan(0.5f * fov * 3.14159265f / 180.0f);
    const float aspect = (float)w / (float)h;
    const float sx = aspect >= 1.0f ? tan_half * aspect : tan_half;
    const float sy = aspect >= 1.0f ? tan_half : tan_half / aspect;
    std::atomic<int> next_row{0};
    std::atomic<uint64_t> total_rays{0};
    auto worker = [&] {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        uint64_t rays = 0;
        for (int y; (y = next_row.fetch_add(1)) < h;)
            for (int x = 0; x < w; ++x)
                for (int s = 0; s < spp; ++s) {
                    Rng rng{((uint64_t)(y * w + x) << 20) + (uint64_t)s};
                    const float px = (x + rng.next()) / w * 2.0f - 1.0f;
                    const float py = 1.0f - (y + rng.next()) / h * 2.0f;
                    const V3 d = unit(f + right * (px * sx) + u * (py * sy));
                    rays += trace(sc, &ctx, cam, d, maxdepth, &rng);
                }
        total_rays += rays;
    };
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
        pool.emplace_back(worker);
    for (auto& t : pool)
        t.join();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double paths = (double)w * h * spp;
    std::printf("embree=%s threads=%d triangles=%d resolution=%dx%d spp=%d maxdepth=%d "
                "rays=%llu seconds=%.3f rays_per_s=%.4g rays_per_s_per_thread=%.4g "
                "paths_per_s=%.4g rays_per_path=%.2f\n",
                RTC_VERSION_STRING, threads, n, w, h, spp, maxdepth,
                (unsigned long long)total_rays.load(), secs, total_rays / secs,
                total_rays / secs / threads, paths / secs, total_rays / paths);
    rtcReleaseScene(sc.rtc);
    rtcReleaseDevice(dev);
    return 0;
}
