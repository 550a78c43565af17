/* Small dense linear algebra for hlrobot's compiled kernels (row-major, double precision).
 *
 * Header-only (static functions): included by the emulator's cycle kernel and the Eq. 9
 * controller kernel. Sizes are tiny (6 x 6, 7 x 7), so plain loops beat any library call.
 */
#ifndef HLROBOT_SMALL_LINALG_H
#define HLROBOT_SMALL_LINALG_H

#include <math.h>
#include <string.h>

#define HL_PI 3.14159265358979323846

/* Cholesky of a symmetric positive definite n x n (row-major) in place: lower triangle = L. */
static int cholesky(double *A, int n) {
    for (int j = 0; j < n; j++) {
        double s = A[j * n + j];
        for (int k = 0; k < j; k++) s -= A[j * n + k] * A[j * n + k];
        if (!(s > 0.0)) return -1;
        double ljj = sqrt(s);
        A[j * n + j] = ljj;
        for (int i = j + 1; i < n; i++) {
            double t = A[i * n + j];
            for (int k = 0; k < j; k++) t -= A[i * n + k] * A[j * n + k];
            A[i * n + j] = t / ljj;
        }
    }
    return 0;
}

/* Solve L L^T x = b in place (b of length n). */
static void chol_solve(const double *L, int n, double *b) {
    for (int i = 0; i < n; i++) {
        double t = b[i];
        for (int k = 0; k < i; k++) t -= L[i * n + k] * b[k];
        b[i] = t / L[i * n + i];
    }
    for (int i = n - 1; i >= 0; i--) {
        double t = b[i];
        for (int k = i + 1; k < n; k++) t -= L[k * n + i] * b[k];
        b[i] = t / L[i * n + i];
    }
}

/* Eigen-decomposition of a symmetric 6 x 6 by cyclic Jacobi rotations: A = V diag(w) V^T.
 * A is destroyed. Converges quadratically; 50 sweeps is far beyond what a 6 x 6 needs. */
static void jacobi6_rotate(double *A, double *w, double *V);
static void jacobi6(double *A, double *w, double *V) {
    memset(V, 0, sizeof(double) * 36);
    for (int i = 0; i < 6; i++) V[i * 6 + i] = 1.0;
    jacobi6_rotate(A, w, V);
}

/* The rotations of jacobi6 on A, accumulated onto V as given (V0 orthogonal, A = V0^T S V0:
 * then S = V diag(w) V^T -- a warm start from a nearby S's eigenvectors needs ~2 sweeps, not ~6). */
static void jacobi6_rotate(double *A, double *w, double *V) {
    const int n = 6;
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = 0.0, diag = 0.0;
        for (int p = 0; p < n; p++) {
            diag += A[p * n + p] * A[p * n + p];
            for (int q = p + 1; q < n; q++) off += A[p * n + q] * A[p * n + q];
        }
        if (off <= 1e-32 * diag || off == 0.0) break;
        for (int p = 0; p < n - 1; p++) {
            for (int q = p + 1; q < n; q++) {
                double apq = A[p * n + q];
                if (apq == 0.0) continue;
                double theta = (A[q * n + q] - A[p * n + p]) / (2.0 * apq);
                double t = (theta >= 0.0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
                double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < n; k++) { /* columns p, q */
                    double akp = A[k * n + p], akq = A[k * n + q];
                    A[k * n + p] = c * akp - s * akq;
                    A[k * n + q] = s * akp + c * akq;
                }
                for (int k = 0; k < n; k++) { /* rows p, q */
                    double apk = A[p * n + k], aqk = A[q * n + k];
                    A[p * n + k] = c * apk - s * aqk;
                    A[q * n + k] = s * apk + c * aqk;
                }
                for (int k = 0; k < n; k++) {
                    double vkp = V[k * n + p], vkq = V[k * n + q];
                    V[k * n + p] = c * vkp - s * vkq;
                    V[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    for (int i = 0; i < n; i++) w[i] = A[i * n + i];
}

/* Rotation vector of the 3 x 3 R (row-major); the same branches as hlrobot.geometry.so3.log_so3. */
static void log_so3(const double *R, double *out) {
    double cos_t = 0.5 * (R[0] + R[4] + R[8] - 1.0);
    if (cos_t > 1.0) cos_t = 1.0;
    if (cos_t < -1.0) cos_t = -1.0;
    double theta = acos(cos_t);
    double vx = R[7] - R[5], vy = R[2] - R[6], vz = R[3] - R[1];
    double k;
    if (theta < 1e-6) {
        k = 0.5 + theta * theta / 12.0;
    } else if (HL_PI - theta < 1e-4) {
        double B[9];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) B[i * 3 + j] = 0.5 * (R[i * 3 + j] + R[j * 3 + i]) - (i == j ? cos_t : 0.0);
        int i = 0;
        if (B[4] > B[0]) i = 1;
        if (B[8] > B[i * 4]) i = 2;
        double den = B[i * 4] * (1.0 - cos_t);
        den = sqrt(den > 1e-12 ? den : 1e-12);
        double ax = B[0 * 3 + i] / den, ay = B[1 * 3 + i] / den, az = B[2 * 3 + i] / den;
        if (ax * vx + ay * vy + az * vz < 0.0) { ax = -ax; ay = -ay; az = -az; }
        out[0] = ax * theta; out[1] = ay * theta; out[2] = az * theta;
        return;
    } else {
        k = theta / (2.0 * sin(theta));
    }
    out[0] = k * vx; out[1] = k * vy; out[2] = k * vz;
}

#endif
