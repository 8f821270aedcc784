/* mechanism.c: the piston / rod / crank mechanism (mechanism.py): the crank pin's kinematics on
 * the tilting crank and the Newton-Euler rows of the 12 mechanism unknowns. */
typedef struct {
    double theta, dtheta, xc, yc, beta, gamma, dxc, dyc, dbeta, dgamma;
} Crank;

typedef struct {
    double pin[3], jac[3][3], conv[3], xb, dxb, alpha, dalpha;
} Kinematics;

static void rot_x(double c, double s, int order, const double v[3], double o[3])
{
    double x = v[0], y = v[1], z = v[2];
    if (order == 0) { o[0] = x; o[1] = c * y - s * z; o[2] = s * y + c * z; }
    else if (order == 1) { o[0] = 0.0; o[1] = -s * y - c * z; o[2] = c * y - s * z; }
    else { o[0] = 0.0; o[1] = -c * y + s * z; o[2] = -s * y - c * z; }
}

static void rot_y(double c, double s, int order, const double v[3], double o[3])
{
    double x = v[0], y = v[1], z = v[2];
    if (order == 0) { o[0] = c * x + s * z; o[1] = y; o[2] = -s * x + c * z; }
    else if (order == 1) { o[0] = -s * x + c * z; o[1] = 0.0; o[2] = -c * x - s * z; }
    else { o[0] = -c * x - s * z; o[1] = 0.0; o[2] = s * x - c * z; }
}

static void xyz(double cb, double sb, double cg, double sg, int i, int j, const double zk[3], double o[3])
{
    double t[3];
    rot_y(cg, sg, j, zk, t);
    rot_x(cb, sb, i, t, o);
}

static int kinematics(const Kernel *kernel, const Crank *s, Kinematics *k, Failure *fail)
{
    double rc = kernel->cfg.crank_radius, l = kernel->cfg.rod_length;
    double ct = cos(s->theta), st = sin(s->theta), cb = cos(s->beta), sb = sin(s->beta);
    double cg = cos(s->gamma), sg = sin(s->gamma);
    double z0[3] = {rc * ct, rc * st, -kernel->cfg.pin_offset}, z1[3] = {-rc * st, rc * ct, 0.0};
    double z2[3] = {-rc * ct, -rc * st, 0.0}, col[3];
    xyz(cb, sb, cg, sg, 0, 0, z0, k->pin);
    xyz(cb, sb, cg, sg, 0, 0, z1, col);
    for (int r = 0; r < 3; r++) k->jac[r][0] = col[r];
    xyz(cb, sb, cg, sg, 1, 0, z0, col);
    for (int r = 0; r < 3; r++) k->jac[r][1] = col[r];
    xyz(cb, sb, cg, sg, 0, 1, z0, col);
    for (int r = 0; r < 3; r++) k->jac[r][2] = col[r];
    double wt = s->dtheta, wb = s->dbeta, wg = s->dgamma;
    double t0[3], t1[3], t2[3], t3[3], t4[3], t5[3];
    xyz(cb, sb, cg, sg, 0, 0, z2, t0);
    xyz(cb, sb, cg, sg, 2, 0, z0, t1);
    xyz(cb, sb, cg, sg, 0, 2, z0, t2);
    xyz(cb, sb, cg, sg, 1, 0, z1, t3);
    xyz(cb, sb, cg, sg, 0, 1, z1, t4);
    xyz(cb, sb, cg, sg, 1, 1, z0, t5);
    for (int r = 0; r < 3; r++)
        k->conv[r] = t0[r] * (wt * wt) + t1[r] * (wb * wb) + t2[r] * (wg * wg)
                     + t3[r] * (2.0 * wt * wb) + t4[r] * (2.0 * wt * wg) + t5[r] * (2.0 * wb * wg);
    double vel0 = k->jac[0][0] * wt + k->jac[0][1] * wb + k->jac[0][2] * wg;
    double vel1 = k->jac[1][0] * wt + k->jac[1][1] * wb + k->jac[1][2] * wg;
    double sin_a = (k->pin[1] + s->yc) / l;
    if (!(fabs(sin_a) < 1.0)) { fail->kind = FAILURE_PIN_OUT_OF_REACH; return 0; }
    k->alpha = asin(sin_a);
    double cos_a = cos(k->alpha);
    k->dalpha = (vel1 + s->dyc) / (l * cos_a);
    k->xb = k->pin[0] + s->xc + l * cos_a;
    k->dxb = vel0 + s->dxc - l * sin_a * k->dalpha;
    return 1;
}

static Crank crank_of(const Kernel *kernel, const double *x, const double *v)
{
    const double *q = x + 1, *dq = v + 1;
    const int *crank = kernel->cfg.crank_dofs;
    Crank s = {x[0], v[0], q[crank[0]], q[crank[1]], q[crank[2]], q[crank[3]],
               dq[crank[0]], dq[crank[1]], dq[crank[2]], dq[crank[3]]};
    return s;
}

/* the Newton-Euler rows of mechanism.Mechanism.rows, written into kernel->a and kernel->rhs */
static void mechanism_rows(Kernel *kernel, const Crank *s, const Kinematics *k, double gas_force, double torque)
{
    const Config *cfg = &kernel->cfg;
    int m0 = kernel->ndof;   /* column of mechanism unknown j: m0 + j; row of mechanism equation i: m0 + i */
    const int *crank = kernel->cfg.crank_dofs;
    double mp = cfg->piston_mass, mcr = cfg->rod_mass, la = cfg->rod_cm_from_crank_pin;
    double l = cfg->rod_length, mc = cfg->crank_mass, ec = cfg->crank_cm_offset;
    double sa = sin(k->alpha), ca = cos(k->alpha), da2 = k->dalpha * k->dalpha, lb = l - la;
    double st = sin(s->theta), ct = cos(s->theta);
    double rx = k->pin[0], ry = k->pin[1], rz = k->pin[2];
    enum { FBX, FBY, FBZ, NY, NZ, FAX, FAY, FAZ, FCZ, TDD, XDD, ADD };
#define M(i, j) A(m0 + (i), m0 + (j))
#define MC(i, j) A(m0 + (i), crank[j])
    double *rhs = kernel->rhs + m0;
    M(0, XDD) = mp; M(0, FBX) = -1.0; rhs[0] = gas_force;
    M(1, FBY) = -1.0; M(1, NY) = -1.0; rhs[1] = 0.0;
    M(2, FBZ) = -1.0; M(2, NZ) = -1.0; rhs[2] = 0.0;
    M(3, XDD) = mcr; M(3, ADD) = mcr * lb * sa; M(3, FAX) = -1.0; M(3, FBX) = 1.0;
    rhs[3] = -mcr * lb * ca * da2;
    M(4, ADD) = mcr * lb * ca; M(4, FAY) = -1.0; M(4, FBY) = 1.0;
    rhs[4] = mcr * lb * sa * da2;
    M(5, FAZ) = -1.0; M(5, FBZ) = 1.0; M(5, TDD) = mcr * k->jac[2][0];
    MC(5, 2) = mcr * k->jac[2][1]; MC(5, 3) = mcr * k->jac[2][2];
    rhs[5] = -mcr * k->conv[2];
    M(6, ADD) = cfg->rod_inertia;
    M(6, FAX) = -la * sa; M(6, FAY) = -la * ca; M(6, FBX) = -lb * sa; M(6, FBY) = -lb * ca;
    rhs[6] = 0.0;
    M(7, XDD) = 1.0; M(7, ADD) = l * sa; M(7, TDD) = -k->jac[0][0];
    MC(7, 0) = -1.0; MC(7, 2) = -k->jac[0][1]; MC(7, 3) = -k->jac[0][2];
    rhs[7] = k->conv[0] - l * ca * da2;
    M(8, ADD) = l * ca; M(8, TDD) = -k->jac[1][0];
    MC(8, 1) = -1.0; MC(8, 2) = -k->jac[1][1]; MC(8, 3) = -k->jac[1][2];
    rhs[8] = k->conv[1] + l * sa * da2;
    M(9, FBZ) = 1.0; rhs[9] = 0.0;
    M(10, FCZ) = 1.0; M(10, FAZ) = -1.0; rhs[10] = 0.0;
    M(11, TDD) = cfg->polar_inertia; MC(11, 0) = -mc * ec * st; MC(11, 1) = mc * ec * ct;
    M(11, FAY) = rx; M(11, FAX) = -ry;
    rhs[11] = torque;
    /* what the mechanism adds to the crank-node rows of the shaft */
    A(crank[0], m0 + FAX) = 1.0; A(crank[1], m0 + FAY) = 1.0;
    A(crank[0], m0 + TDD) = -mc * ec * st; A(crank[1], m0 + TDD) = mc * ec * ct;
    A(crank[2], m0 + FAY) = -rz; A(crank[2], m0 + FAZ) = ry;
    A(crank[3], m0 + FAX) = rz; A(crank[3], m0 + FAZ) = -rx;
    kernel->rhs[crank[0]] += mc * ec * s->dtheta * s->dtheta * ct;
    kernel->rhs[crank[1]] += mc * ec * s->dtheta * s->dtheta * st;
#undef M
#undef MC
}
