/* The roll and the skid on the tangent plane, sample after sample, in C (putter/world/plane_roll.py drives it).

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

int64_t params_size(void) { return sizeof(Params); }
int64_t state_size(void) { return sizeof(State); }

/* A module with no Python functions: setuptools builds and places this file as an extension, and
   putter/world/plane_roll.py loads roll_plane from it with ctypes. */
static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_plane_roll", NULL, -1, NULL};

PyMODINIT_FUNC PyInit__plane_roll(void) { return PyModule_Create(&module); }
