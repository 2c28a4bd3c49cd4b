/* Embree 3 on Velum's own PRT rays: the optional, dev-only comparison the PRT issue asks for
 * (Embree is never a dependency of Velum). `benches/embree/run.sh` builds and runs it.
 *
 * Input (little endian, written by `examples/prt_rays.rs`):
 *   u32 vertices, u32 triangles, u32 rays per vertex, f32 t_min,
 *   vertices × 3 f32 positions, triangles × 3 u32 indices,
 *   per vertex: 3 f32 ray origin, rays × 3 f32 directions,
 *   u64 the number of rays Velum found occluded.
 *
 * Usage: occlusion RAYS.bin [threads=2] [repeats=3] [high|medium]
 *
 * Output: one line per Embree path (single rays rtcOccluded1; the stream rtcOccluded1M over a
 * vertex's rays, flagged coherent and incoherent; 16-ray packets rtcOccluded16), with wall
 * time, CPU time of the process, rays per CPU-second and the occluded count. */
#define _GNU_SOURCE
#include <embree3/rtcore.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static uint32_t nv, nt, nrays;
static float t_min;
static float *positions, *origins, *dirs;
static uint32_t *indices;
static RTCScene scene;
static atomic_uint next_vertex;
static atomic_ullong occluded_total;
static int path;

enum { SINGLE, STREAM_COHERENT, STREAM_INCOHERENT, PACKET16, PATHS };
static const char *names[PATHS] = {"rtcOccluded1 (single rays)", "rtcOccluded1M coherent (stream)",
                                   "rtcOccluded1M incoherent (stream)", "rtcOccluded16 (packets)"};

static double seconds(clockid_t c) {
    struct timespec t;
    clock_gettime(c, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void *worker(void *arg) {
    (void)arg;
    struct RTCRay *rays = aligned_alloc(64, sizeof(struct RTCRay) * nrays);
    unsigned long long count = 0;
    struct RTCIntersectContext ctx;
    for (;;) {
        uint32_t start = atomic_fetch_add(&next_vertex, 64);
        if (start >= nv) break;
        uint32_t end = start + 64 < nv ? start + 64 : nv;
        for (uint32_t v = start; v < end; v++) {
            const float *o = origins + 3 * (size_t)v;
            const float *d = dirs + 3 * (size_t)v * nrays;
            if (path == PACKET16) {
                rtcInitIntersectContext(&ctx);
                ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
                for (uint32_t k = 0; k < nrays; k += 16) {
                    struct RTCRay16 r;
                    int valid[16];
                    for (int i = 0; i < 16; i++) {
                        uint32_t j = k + i;
                        valid[i] = j < nrays ? -1 : 0;
                        if (j >= nrays) j = k;
                        r.org_x[i] = o[0]; r.org_y[i] = o[1]; r.org_z[i] = o[2];
                        r.dir_x[i] = d[3 * j]; r.dir_y[i] = d[3 * j + 1]; r.dir_z[i] = d[3 * j + 2];
                        r.tnear[i] = t_min; r.tfar[i] = INFINITY; r.time[i] = 0;
                        r.mask[i] = 0xFFFFFFFF; r.id[i] = j; r.flags[i] = 0;
                    }
                    rtcOccluded16(valid, scene, &ctx, &r);
                    for (int i = 0; i < 16; i++) count += valid[i] && r.tfar[i] < 0;
                }
                continue;
            }
            for (uint32_t k = 0; k < nrays; k++) {
                struct RTCRay *r = rays + k;
                r->org_x = o[0]; r->org_y = o[1]; r->org_z = o[2];
                r->dir_x = d[3 * k]; r->dir_y = d[3 * k + 1]; r->dir_z = d[3 * k + 2];
                r->tnear = t_min; r->tfar = INFINITY; r->time = 0;
                r->mask = 0xFFFFFFFF; r->id = k; r->flags = 0;
            }
            rtcInitIntersectContext(&ctx);
            if (path == SINGLE) {
                for (uint32_t k = 0; k < nrays; k++) rtcOccluded1(scene, &ctx, rays + k);
            } else {
                ctx.flags = path == STREAM_COHERENT ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT
                                                    : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
                rtcOccluded1M(scene, &ctx, rays, nrays, sizeof(struct RTCRay));
            }
            for (uint32_t k = 0; k < nrays; k++) count += rays[k].tfar < 0;
        }
    }
    atomic_fetch_add(&occluded_total, count);
    free(rays);
    return NULL;
}

static void read_all(FILE *f, void *p, size_t bytes, const char *what) {
    if (fread(p, 1, bytes, f) != bytes) {
        fprintf(stderr, "occlusion: short read of %s\n", what);
        exit(1);
    }
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: occlusion RAYS.bin [threads] [repeats]\n");
        return 2;
    }
    int threads = argc > 2 ? atoi(argv[2]) : 2;
    int repeats = argc > 3 ? atoi(argv[3]) : 3;
    /* BVH build quality: high (spatial splits, the default here) or medium (Embree's own default). */
    int high = !(argc > 4 && strcmp(argv[4], "medium") == 0);
    FILE *f = fopen(argv[1], "rb");
    if (!f) { perror(argv[1]); return 1; }
    uint32_t head[3];
    read_all(f, head, sizeof head, "header");
    nv = head[0]; nt = head[1]; nrays = head[2];
    read_all(f, &t_min, 4, "t_min");
    positions = malloc(12 * (size_t)nv);
    indices = malloc(12 * (size_t)nt);
    origins = malloc(12 * (size_t)nv);
    dirs = malloc(12 * (size_t)nv * nrays);
    read_all(f, positions, 12 * (size_t)nv, "positions");
    read_all(f, indices, 12 * (size_t)nt, "indices");
    for (uint32_t v = 0; v < nv; v++) {
        read_all(f, origins + 3 * (size_t)v, 12, "origin");
        read_all(f, dirs + 3 * (size_t)v * nrays, 12 * (size_t)nrays, "directions");
    }
    unsigned long long velum_occluded;
    read_all(f, &velum_occluded, 8, "Velum's count");
    fclose(f);

    char config[64];
    snprintf(config, sizeof config, "threads=%d", threads);
    RTCDevice device = rtcNewDevice(config);
    if (!device) { fprintf(stderr, "occlusion: rtcNewDevice failed\n"); return 1; }
    printf("embree %s, %u vertices, %u triangles, %u rays each, t_min %g, %d threads\n",
           RTC_VERSION_STRING, nv, nt, nrays, t_min, threads);
    double w0 = seconds(CLOCK_MONOTONIC), c0 = seconds(CLOCK_PROCESS_CPUTIME_ID);
    scene = rtcNewScene(device);
    rtcSetSceneBuildQuality(scene, high ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_MEDIUM);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    float *vb = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, nv);
    uint32_t *ib = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, nt);
    memcpy(vb, positions, 12 * (size_t)nv);
    memcpy(ib, indices, 12 * (size_t)nt);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
    printf("build (%s quality): %.3f s wall, %.3f CPU-s\n", high ? "high" : "medium",
           seconds(CLOCK_MONOTONIC) - w0,
           seconds(CLOCK_PROCESS_CPUTIME_ID) - c0);
    printf("Velum's occluded count on these rays: %llu\n", velum_occluded);

    double total = (double)nv * nrays;
    for (int rep = 0; rep < repeats; rep++) {
        for (path = 0; path < PATHS; path++) {
            atomic_store(&next_vertex, 0);
            atomic_store(&occluded_total, 0);
            pthread_t t[64];
            double w = seconds(CLOCK_MONOTONIC), c = seconds(CLOCK_PROCESS_CPUTIME_ID);
            for (int i = 0; i < threads; i++) pthread_create(&t[i], NULL, worker, NULL);
            for (int i = 0; i < threads; i++) pthread_join(t[i], NULL);
            w = seconds(CLOCK_MONOTONIC) - w;
            c = seconds(CLOCK_PROCESS_CPUTIME_ID) - c;
            printf("%-36s %.3f s wall, %.3f CPU-s, %.2f M rays per CPU-s, occluded %llu\n",
                   names[path], w, c, total / c * 1e-6,
                   (unsigned long long)atomic_load(&occluded_total));
        }
    }
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
    return 0;
}
