/* The roll and the skid on the tangent plane, sample after sample, in C (putter/world/plane_roll.py drives it):
   with MuJoCo's contact (roll_plane), or as a rigid sphere (roll_sphere, below).

   The same loop as putter.world.roll.Roll.run with Roll.step_sample on the plane (putter/world/roll.py), with the
   same floating-point operations in the same order, so that its trajectories are bit-identical to
   the Python loop's (tests/test_plane_roll.py). For that it is compiled without FMA contraction
   (-ffp-contract=off), and both take lengths as sqrt(dx dx + dy dy) (putter.world.roll.length), as
   C's hypot and Python's math.hypot round differently in the last bit.

   It knows nothing of MuJoCo's structs: it calls mj_step through a function pointer, and reads
   and writes the state through pointers into MjData's arrays that Python hands it. MjData's time
   it cannot see, so it adds up the steps' timesteps itself, as mj_step does (Python checks that
   the two agree). An mju_error inside mj_step ends the process here (the bindings would raise).
   Python's ctypes twins of Params and State check their sizes against params_size and
   state_size, so that a kernel built from an older source is refused. */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

typedef void (*step_fn)(const void *model, void *data);

/* Why roll_plane returned: the values of plane_roll.Stop. */
enum { ZONE = 1, FULL, WARNED, BAD_STATE, HOLED, OFF_GREEN, AT_REST, TIMEOUT, SAMPLED };

typedef struct {
    const double *grid[3];  /* the uncarved heights and their x and y gradients, rows along y */
    int64_t ncols, last_row, last_col;
    double x0, y0, cell_x, cell_y;
    const uint8_t *mask;  /* putter.world.roll.OnGreenMask's grid, or NULL for the green's rectangle */
    int64_t mask_cols;
    double mask_scale_x, mask_scale_y, size_x, size_y;
    double hole_x, hole_y, zone_m, cup_radius_m, drop_z, floor_m, rest_speed_mps, time_limit_s;
    int64_t rest_samples, sample_steps;
    int64_t plane_steps;      /* the steps of a sample on the plane: rolling, or skidding at the skid timestep */
    int64_t sample_limit;     /* return SAMPLED once this many rows are taken (the skid's slip is checked in Python) */
    double timestep_s, plane_timestep_s;  /* the template's, and the plane phase's (the roll's or the skid's) */
} Params;

typedef struct {
    step_fn step;
    const void *model;
    void *data;
    double *qpos, *qvel, *mocap_pos, *mocap_quat;  /* the ball's 7 and 6, the plane's 3 and 4 */
    const int32_t *warnings;                      /* MjData.warning.number ... */
    int64_t warning_stride, nwarnings;            /* ... its stride in int32s, its length */
    const double *arm_pos, *arm_quat;             /* the arm bodies' xpos (2 x 3) and xquat (2 x 4) */
    double *times, *ball, *arm_pos_out, *arm_quat_out;  /* the samples' rows (putter.world.roll.Samples) */
    int64_t capacity;
} State;

/* putter.world.roll.length. */
static double length(double dx, double dy) { return sqrt(dx * dx + dy * dy); }

/* TangentPlane.surface: (height, dh/dx, dh/dy) bilinearly interpolated, clamped to the grid. */
static void surface(const Params *p, double x, double y, double out[3]) {
    double col = (x - p->x0) / p->cell_x, row = (y - p->y0) / p->cell_y;
    if (col < 0.0) col = 0.0;
    if (p->last_col + 1.0 < col) col = p->last_col + 1.0;
    if (row < 0.0) row = 0.0;
    if (p->last_row + 1.0 < row) row = p->last_row + 1.0;
    int64_t j = (int64_t)col, i = (int64_t)row;
    if (j > p->last_col) j = p->last_col;
    if (i > p->last_row) i = p->last_row;
    double fx = col - j, fy = row - i, fxy = fx * fy;
    for (int k = 0; k < 3; k++) {
        const double *g = p->grid[k] + i * p->ncols + j;
        double v00 = g[0], v01 = g[1], v10 = g[p->ncols], v11 = g[p->ncols + 1];
        out[k] = v00 + (v01 - v00) * fx + (v10 - v00) * fy + (v11 - v10 - v01 + v00) * fxy;
    }
}

/* TangentPlane.place: the plane through the surface point, its normal (-h_x, -h_y, 1) / |.|. */
static void place(const Params *p, State *s, double x, double y) {
    double v[3];
    surface(p, x, y, v);
    double nz = 1.0 / sqrt(1.0 + v[1] * v[1] + v[2] * v[2]);
    double w = 1.0 + nz, qx = v[2] * nz, qy = -v[1] * nz;
    double scale = 1.0 / sqrt(w * w + qx * qx + qy * qy);
    s->mocap_pos[0] = x;
    s->mocap_pos[1] = y;
    s->mocap_pos[2] = v[0];
    s->mocap_quat[0] = w * scale;
    s->mocap_quat[1] = qx * scale;
    s->mocap_quat[2] = qy * scale;
    s->mocap_quat[3] = 0.0;
}

/* OnGreenMask.__call__ (nearbyint rounds half to even, as Python's round). */
static int on_green(const Params *p, double x, double y) {
    if (!(0.0 <= x && x <= p->size_x && 0.0 <= y && y <= p->size_y)) return 0;
    if (!p->mask) return 1;
    return p->mask[(int64_t)nearbyint(y * p->mask_scale_y) * p->mask_cols + (int64_t)nearbyint(x * p->mask_scale_x)] != 0;
}

/* Roll on the plane while the ball cannot reach the cup zone within the next sample: place and
   step, record the sample at row *n, then the stop checks of Roll.stop_after_sample, until a stop or
   sample_limit rows. *still counts the samples at rest so far and *time is the data's time; both are
   carried across calls. BAD_STATE means that one of stop_after_sample's SimulationError checks fails
   on the state left. */
int roll_plane(const Params *p, State *s, int64_t *n, int64_t *still, double *time) {
    for (;;) {
        double x = s->qpos[0], y = s->qpos[1];
        double reach_m = length(s->qvel[0], s->qvel[1]) * (double)p->sample_steps * p->timestep_s;
        if (!(length(x - p->hole_x, y - p->hole_y) - reach_m >= p->zone_m)) return ZONE;  /* Roll._clear_of_the_cup_zone */
        if (*n >= s->capacity) return FULL;
        for (int64_t k = 0; k < p->plane_steps; k++) {
            x = s->qpos[0];
            y = s->qpos[1];
            if (k && !isfinite(x + y)) return BAD_STATE;  /* no grid cell to place on */
            place(p, s, x, y);
            s->step(s->model, s->data);
            *time += p->plane_timestep_s;
        }
        for (int64_t w = 0; w < s->nwarnings; w++)
            if (s->warnings[w * s->warning_stride]) return WARNED;
        int64_t row = (*n)++;
        s->times[row] = *time;
        memcpy(s->ball + 7 * row, s->qpos, 7 * sizeof(double));
        memcpy(s->arm_pos_out + 6 * row, s->arm_pos, 6 * sizeof(double));
        memcpy(s->arm_quat_out + 8 * row, s->arm_quat, 8 * sizeof(double));
        double z;
        x = s->qpos[0];
        y = s->qpos[1];
        z = s->qpos[2];
        if (!isfinite(x + y + z) || z < p->floor_m || z < s->mocap_pos[2]) return BAD_STATE;
        if (length(x - p->hole_x, y - p->hole_y) < p->cup_radius_m && z < p->drop_z) return HOLED;
        if (!on_green(p, x, y)) return OFF_GREEN;
        double vx = s->qvel[0], vy = s->qvel[1], vz = s->qvel[2];
        *still = sqrt(vx * vx + vy * vy + vz * vz) < p->rest_speed_mps ? *still + 1 : 0;
        if (*still >= p->rest_samples) return AT_REST;
        if (*time >= p->time_limit_s) return TIMEOUT;
        if (*n >= p->sample_limit) return SAMPLED;
    }
}

/* ---- the rolling sphere: the same roll and skid without MuJoCo (putter/world/rolling_sphere.py) ---------- */

/* The sphere's modes (putter.world.rolling_sphere.Mode). */
enum { FLIGHT = 0, SKID = 1, ROLL = 2 };

typedef struct {
    double gravity, radius, skid_mu, roll_resistance;  /* g, r, the skid's mu_s, mu_r / r */
    double timestep_s, roll_timestep_s;                /* a substep: flying or skidding, and rolling */
    int64_t substeps, roll_substeps;                   /* the substeps of a trajectory sample */
} Sphere;

/* The ball: centre p, orientation q (w, x, y, z), velocity v, angular velocity w in the world frame. */
enum { PX, PY, PZ, QW, QX, QY, QZ, VX, VY, VZ, WX, WY, WZ, BALL_SIZE };

/* The green under (x, y): its height and its unit normal (-h_x, -h_y, 1) / |.|, as `place` makes it. */
static double normal_at(const Params *p, double x, double y, double n[3]) {
    double v[3];
    surface(p, x, y, v);
    double nz = 1.0 / sqrt(1.0 + v[1] * v[1] + v[2] * v[2]);
    n[0] = -v[1] * nz;
    n[1] = -v[2] * nz;
    n[2] = nz;
    return v[0];
}

static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross(const double a[3], const double b[3], double out[3]) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* The contact point's velocity v + w x (-r n). */
static void slip_of(const Sphere *sp, const double *b, const double n[3], double u[3]) {
    double wn[3];
    cross(b + WX, n, wn);
    for (int k = 0; k < 3; k++) u[k] = b[VX + k] - sp->radius * wn[k];
}

/* A friction impulse per unit mass j in the plane, at the contact point: v += j, w += (-r n x j) / I. */
static void push(const Sphere *sp, double *b, const double n[3], const double j[3]) {
    double nj[3];
    cross(n, j, nj);
    double spin = -2.5 / sp->radius;  /* -r / (2/5 r^2) */
    for (int k = 0; k < 3; k++) {
        b[VX + k] += j[k];
        b[WX + k] += spin * nj[k];
    }
}

/* The impulse that stops the contact point slipping: j = -(2/7) u. */
static void grip(const Sphere *sp, double *b, const double n[3], const double u[3]) {
    double j[3] = {-2.0 / 7.0 * u[0], -2.0 / 7.0 * u[1], -2.0 / 7.0 * u[2]};
    push(sp, b, n, j);
}

/* The centre on the green (its distance r from the tangent plane at (x, y)) and the velocity in the
   plane, turned into it at the same speed. */
static void follow(const Sphere *sp, double *b, double h, const double n[3]) {
    b[PZ] = h + sp->radius / n[2];
    double vn = dot(b + VX, n), speed2 = dot(b + VX, b + VX);
    double t[3] = {b[VX] - vn * n[0], b[VY] - vn * n[1], b[VZ] - vn * n[2]};
    double t2 = dot(t, t);
    double scale = t2 > 0.0 ? sqrt(speed2 / t2) : 0.0;
    for (int k = 0; k < 3; k++) b[VX + k] = t[k] * scale;
}

/* q += dt/2 (0, w) q, normalised. */
static void turn(double *b, double dt) {
    double h = 0.5 * dt, w = b[QW], x = b[QX], y = b[QY], z = b[QZ], ax = b[WX], ay = b[WY], az = b[WZ];
    double qw = w - h * (ax * x + ay * y + az * z);
    double qx = x + h * (ax * w + (ay * z - az * y));
    double qy = y + h * (ay * w + (az * x - ax * z));
    double qz = z + h * (az * w + (ax * y - ay * x));
    double scale = 1.0 / sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
    b[QW] = qw * scale;
    b[QX] = qx * scale;
    b[QY] = qy * scale;
    b[QZ] = qz * scale;
}

/* p += v dt + a dt^2 / 2, v += a dt. */
static void move(double *b, const double a[3], double dt) {
    double half = 0.5 * dt * dt;
    for (int k = 0; k < 3; k++) {
        b[PX + k] += b[VX + k] * dt + a[k] * half;
        b[VX + k] += a[k] * dt;
    }
}

/* One substep of the sphere (putter.world.rolling_sphere.substep). */
static void substep(const Params *p, const Sphere *sp, double *b, int64_t *mode, double dt) {
    double n[3], g = sp->gravity, r = sp->radius;
    if (*mode == FLIGHT) {
        double a[3] = {0.0, 0.0, -g};
        move(b, a, dt);
        turn(b, dt);
        double h = normal_at(p, b[PX], b[PY], n);
        double vn = dot(b + VX, n);
        if ((b[PZ] - h) * n[2] > r || vn >= 0.0) return;  /* still above the green, or leaving it */
        /* landing: the normal speed is lost, and friction acts on the slip with mu_s of that impulse */
        for (int k = 0; k < 3; k++) b[VX + k] -= vn * n[k];
        b[PZ] = h + r / n[2];
        double u[3];
        slip_of(sp, b, n, u);
        double slip = sqrt(dot(u, u)), limit = -sp->skid_mu * vn;
        if (2.0 / 7.0 * slip <= limit) {
            grip(sp, b, n, u);
            *mode = ROLL;
        } else {
            double j[3] = {-limit * u[0] / slip, -limit * u[1] / slip, -limit * u[2] / slip};
            push(sp, b, n, j);
            *mode = SKID;
        }
        return;
    }
    double h = normal_at(p, b[PX], b[PY], n);
    follow(sp, b, h, n);
    double weight = g * n[2];  /* the normal force per unit mass */
    double gt[3] = {weight * n[0], weight * n[1], weight * n[2] - g};  /* gravity along the plane */
    double a[3];
    if (*mode == SKID) {
        double u[3];
        slip_of(sp, b, n, u);
        double slip = sqrt(dot(u, u)), friction = sp->skid_mu * weight;
        if (slip <= 3.5 * friction * dt) {  /* the slip, falling at 7/2 mu_s g, ends within this substep */
            grip(sp, b, n, u);
            *mode = ROLL;
        } else {
            double f[3] = {-friction * u[0] / slip, -friction * u[1] / slip, -friction * u[2] / slip};
            double nf[3];
            cross(n, f, nf);
            double spin = -2.5 / r * dt;
            for (int k = 0; k < 3; k++) {
                a[k] = gt[k] + f[k];
                b[WX + k] += spin * nf[k];
            }
            move(b, a, dt);
            turn(b, dt);
            return;
        }
    }
    /* rolling: 5/7 of gravity along the plane, less the rolling resistance mu_r / r of the normal force */
    double speed = sqrt(dot(b + VX, b + VX)), resistance = sp->roll_resistance * weight;
    double along = speed, dir[3] = {b[VX], b[VY], b[VZ]};
    if (!(speed > 0.0)) {  /* at rest: it holds unless the slope beats the resistance */
        along = sqrt(dot(gt, gt));
        if (along <= resistance) {
            for (int k = 0; k < 3; k++) b[WX + k] = 0.0;
            return;
        }
        for (int k = 0; k < 3; k++) dir[k] = gt[k];
    }
    for (int k = 0; k < 3; k++) a[k] = 5.0 / 7.0 * (gt[k] - resistance * dir[k] / along);
    if (speed > 0.0 && dot(b + VX, a) * dt + speed * speed <= 0.0) {  /* it stops within this substep */
        for (int k = 0; k < 3; k++) b[VX + k] = b[WX + k] = 0.0;
        return;
    }
    move(b, a, dt);
    double spin = dot(b + WX, n), roll[3];
    cross(n, b + VX, roll);
    for (int k = 0; k < 3; k++) b[WX + k] = roll[k] / r + spin * n[k];
    turn(b, dt);
}

/* roll_plane's loop for the sphere: while the ball cannot reach the cup zone within the next sample,
   `substeps` substeps, the sample's row, then the stop checks, until a stop.
   `ball` and `mode` carry the sphere across calls; the time is the samples' (there are no MuJoCo steps). */
int roll_sphere(const Params *p, const Sphere *sp, State *s, double *b, int64_t *mode, int64_t *n, int64_t *still,
                double *time) {
    for (;;) {
        double reach_m = length(b[VX], b[VY]) * (double)p->sample_steps * p->timestep_s;
        if (!(length(b[PX] - p->hole_x, b[PY] - p->hole_y) - reach_m >= p->zone_m)) return ZONE;
        if (*n >= s->capacity) return FULL;
        /* a sample begun rolling takes the roll's substeps; one begun in the air or skidding, the skid's */
        int rolling = *mode == ROLL;
        int64_t substeps = rolling ? sp->roll_substeps : sp->substeps;
        double dt = rolling ? sp->roll_timestep_s : sp->timestep_s;
        for (int64_t k = 0; k < substeps; k++) {
            substep(p, sp, b, mode, dt);
            *time += dt;
        }
        int64_t row = (*n)++;
        s->times[row] = *time;
        memcpy(s->ball + 7 * row, b, 7 * sizeof(double));
        memcpy(s->arm_pos_out + 6 * row, s->arm_pos, 6 * sizeof(double));
        memcpy(s->arm_quat_out + 8 * row, s->arm_quat, 8 * sizeof(double));
        double x = b[PX], y = b[PY], z = b[PZ];
        if (!isfinite(x + y + z) || z < p->floor_m) return BAD_STATE;
        if (!on_green(p, x, y)) return OFF_GREEN;
        double vx = b[VX], vy = b[VY], vz = b[VZ];
        *still = sqrt(vx * vx + vy * vy + vz * vz) < p->rest_speed_mps ? *still + 1 : 0;
        if (*still >= p->rest_samples) return AT_REST;
        if (*time >= p->time_limit_s) return TIMEOUT;
    }
}

int64_t sphere_size(void) { return sizeof(Sphere); }
int64_t params_size(void) { return sizeof(Params); }
int64_t state_size(void) { return sizeof(State); }

/* A module with no Python functions: setuptools builds and places this file as an extension, and
   putter/world/plane_roll.py loads roll_plane from it with ctypes. */
static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_plane_roll", NULL, -1, NULL};

PyMODINIT_FUNC PyInit__plane_roll(void) { return PyModule_Create(&module); }
