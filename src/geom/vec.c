/* 3x3 matrices, the symmetric eigen-decomposition, and quaternions. */
#include "geom/geom_impl.h"

#include <float.h>
#include <math.h>

/* ---------------------------------------------------------------- matrices */

fc_mat3 fc_m3_mul(const fc_mat3 *a, const fc_mat3 *b)
{
	fc_mat3 r;
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			r.m[i][j] = a->m[i][0] * b->m[0][j] +
			            a->m[i][1] * b->m[1][j] +
			            a->m[i][2] * b->m[2][j];
	return r;
}

fc_mat3 fc_m3_transpose(const fc_mat3 *a)
{
	fc_mat3 r;
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			r.m[i][j] = a->m[j][i];
	return r;
}

double fc_m3_det(const fc_mat3 *a)
{
	const double(*m)[3] = a->m;
	return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
	       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
	       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

/*
 * Cyclic Jacobi: sweep the three off-diagonal entries, zeroing each by a
 * plane rotation A <- J^T A J, and accumulate V <- V J. Convergence is
 * quadratic, so a handful of sweeps reach round-off; the sweep limit only
 * guards against NaN input, which must not loop forever.
 */
void fc_m3_sym_eigen(const fc_mat3 *a, double eval[3], fc_mat3 *evec)
{
	double s[3][3];
	fc_mat3 v = fc_m3_identity();
	double frob = 0;
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++) {
			/* Symmetrise: only the symmetric part has real pairs. */
			s[i][j] = 0.5 * (a->m[i][j] + a->m[j][i]);
			frob += s[i][j] * s[i][j];
		}
	for (int sweep = 0; sweep < 64; sweep++) {
		double off = s[0][1] * s[0][1] + s[0][2] * s[0][2] +
		             s[1][2] * s[1][2];
		if (!(off > 1e-36 * frob))
			break;
		for (int p = 0; p < 2; p++) {
			for (int q = p + 1; q < 3; q++) {
				double apq = s[p][q];
				if (!(fabs(apq) > 0))
					continue;
				double theta = (s[q][q] - s[p][p]) / (2 * apq);
				/* The smaller root of t^2 + 2 theta t - 1 = 0
				 * keeps the rotation angle below pi/4. */
				double t;
				if (fabs(theta) > 1e150)
					t = 0.5 / theta;
				else
					t = (theta >= 0 ? 1.0 : -1.0) /
					    (fabs(theta) + sqrt(theta * theta + 1));
				double c = 1 / sqrt(t * t + 1), sn = t * c;
				for (int k = 0; k < 3; k++) {
					double kp = s[k][p], kq = s[k][q];
					s[k][p] = c * kp - sn * kq;
					s[k][q] = sn * kp + c * kq;
				}
				for (int k = 0; k < 3; k++) {
					double pk = s[p][k], qk = s[q][k];
					s[p][k] = c * pk - sn * qk;
					s[q][k] = sn * pk + c * qk;
				}
				s[p][q] = s[q][p] = 0;
				for (int k = 0; k < 3; k++) {
					double kp = v.m[k][p], kq = v.m[k][q];
					v.m[k][p] = c * kp - sn * kq;
					v.m[k][q] = sn * kp + c * kq;
				}
			}
		}
	}
	/* Sort ascending by insertion, carrying the columns along. */
	int idx[3] = {0, 1, 2};
	for (int i = 1; i < 3; i++)
		for (int j = i; j > 0 && s[idx[j]][idx[j]] < s[idx[j - 1]][idx[j - 1]];
		     j--) {
			int tmp = idx[j];
			idx[j] = idx[j - 1];
			idx[j - 1] = tmp;
		}
	fc_mat3 r;
	for (int j = 0; j < 3; j++) {
		eval[j] = s[idx[j]][idx[j]];
		fc_vec3 c = fc_v3_normalize(fc_v3(v.m[0][idx[j]], v.m[1][idx[j]],
		                                  v.m[2][idx[j]]));
		r.m[0][j] = c.x;
		r.m[1][j] = c.y;
		r.m[2][j] = c.z;
	}
	/* Jacobi rotations keep det +1, but the permutation may flip it. */
	if (fc_m3_det(&r) < 0)
		for (int i = 0; i < 3; i++)
			r.m[i][2] = -r.m[i][2];
	*evec = r;
}

/* ---------------------------------------------------------------- quaternions */

fc_quat fc_quat_normalize(fc_quat q)
{
	double n = sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
	if (!(n > 0) || !isfinite(n))
		return fc_quat_identity();
	fc_quat r = {q.w / n, q.x / n, q.y / n, q.z / n};
	return r;
}

fc_quat fc_quat_from_axis_angle(fc_vec3 axis, double angle)
{
	/* Normalising costs little and forgives a slightly long axis. */
	fc_vec3 u = fc_v3_normalize(axis);
	if (!(fc_v3_norm2(u) > 0))
		return fc_quat_identity();
	double s = sin(0.5 * angle);
	fc_quat q = {cos(0.5 * angle), s * u.x, s * u.y, s * u.z};
	return q;
}

fc_quat fc_quat_exp(fc_vec3 w)
{
	double th = fc_v3_norm(w);
	/* sin(th/2)/th has a removable singularity at 0: below 1e-4 its
	 * Taylor series to th^4 is exact in double precision. */
	double s;
	if (th < 1e-4) {
		double t2 = th * th;
		s = 0.5 - t2 / 48 + t2 * t2 / 3840;
	} else {
		s = sin(0.5 * th) / th;
	}
	fc_quat q = {cos(0.5 * th), s * w.x, s * w.y, s * w.z};
	return fc_quat_normalize(q);
}

fc_vec3 fc_quat_rotate(fc_quat q, fc_vec3 v)
{
	/* v' = v + w t + u x t with t = 2 u x v: 15 multiplies, no matrix. */
	fc_vec3 u = fc_v3(q.x, q.y, q.z);
	fc_vec3 t = fc_v3_scale(fc_v3_cross(u, v), 2);
	return fc_v3_add(fc_v3_axpy(v, q.w, t), fc_v3_cross(u, t));
}

fc_vec3 fc_quat_rotate_inv(fc_quat q, fc_vec3 v)
{
	return fc_quat_rotate(fc_quat_conj(q), v);
}

fc_mat3 fc_quat_to_mat3(fc_quat q)
{
	/* 2/|q|^2 instead of 2 keeps the matrix orthogonal for a slightly
	 * non-unit q, as happens after many integration steps. */
	double n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
	double s = n2 > 0 ? 2 / n2 : 0;
	double xx = s * q.x * q.x, yy = s * q.y * q.y, zz = s * q.z * q.z;
	double xy = s * q.x * q.y, xz = s * q.x * q.z, yz = s * q.y * q.z;
	double wx = s * q.w * q.x, wy = s * q.w * q.y, wz = s * q.w * q.z;
	fc_mat3 r = {{{1 - yy - zz, xy - wz, xz + wy},
	              {xy + wz, 1 - xx - zz, yz - wx},
	              {xz - wy, yz + wx, 1 - xx - yy}}};
	return r;
}

fc_quat fc_quat_from_mat3(const fc_mat3 *r)
{
	/* Shepperd: take the square root of the largest of 4w^2, 4x^2, 4y^2,
	 * 4z^2, so that the divisions below are by at least 1/2. */
	const double(*m)[3] = r->m;
	double tr = m[0][0] + m[1][1] + m[2][2];
	fc_quat q;
	if (tr >= m[0][0] && tr >= m[1][1] && tr >= m[2][2]) {
		double w4 = 2 * sqrt(fmax(1 + tr, 0));
		q.w = 0.25 * w4;
		q.x = (m[2][1] - m[1][2]) / w4;
		q.y = (m[0][2] - m[2][0]) / w4;
		q.z = (m[1][0] - m[0][1]) / w4;
	} else if (m[0][0] >= m[1][1] && m[0][0] >= m[2][2]) {
		double x4 = 2 * sqrt(fmax(1 + m[0][0] - m[1][1] - m[2][2], 0));
		q.x = 0.25 * x4;
		q.w = (m[2][1] - m[1][2]) / x4;
		q.y = (m[0][1] + m[1][0]) / x4;
		q.z = (m[0][2] + m[2][0]) / x4;
	} else if (m[1][1] >= m[2][2]) {
		double y4 = 2 * sqrt(fmax(1 - m[0][0] + m[1][1] - m[2][2], 0));
		q.y = 0.25 * y4;
		q.w = (m[0][2] - m[2][0]) / y4;
		q.x = (m[0][1] + m[1][0]) / y4;
		q.z = (m[1][2] + m[2][1]) / y4;
	} else {
		double z4 = 2 * sqrt(fmax(1 - m[0][0] - m[1][1] + m[2][2], 0));
		q.z = 0.25 * z4;
		q.w = (m[1][0] - m[0][1]) / z4;
		q.x = (m[0][2] + m[2][0]) / z4;
		q.y = (m[1][2] + m[2][1]) / z4;
	}
	/* q and -q are the same rotation; w >= 0 makes the answer unique. */
	if (q.w < 0) {
		q.w = -q.w;
		q.x = -q.x;
		q.y = -q.y;
		q.z = -q.z;
	}
	return fc_quat_normalize(q);
}

fc_quat fc_quat_random(double u1, double u2, double u3)
{
	/* Shoemake (1992): two independent uniform angles on circles whose
	 * radii split the unit 4-sphere by u1 give the Haar measure. */
	u1 = fmin(fmax(u1, 0), 1);
	double r1 = sqrt(1 - u1), r2 = sqrt(u1);
	double a1 = 2 * FC_PI * u2, a2 = 2 * FC_PI * u3;
	fc_quat q = {r2 * cos(a2), r1 * sin(a1), r1 * cos(a1), r2 * sin(a2)};
	return fc_quat_normalize(q);
}
