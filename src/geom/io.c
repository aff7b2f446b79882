/*
 * Mesh writers: binary and ASCII STL, Wavefront OBJ, binary PLY.
 *
 * Every writer goes through fc_file_open/fc_file_commit, so a failure part
 * way (a full disk, a coordinate that a float cannot hold) removes the
 * temporary file and leaves whatever was at `path` before. Degenerate
 * triangles are written as they are, with a zero normal in STL.
 */
#include "geom/geom_impl.h"

#include <float.h>
#include <string.h>

/* ---------------------------------------------------------------- bytes */

static void put_u32(unsigned char *p, uint32_t u)
{
	p[0] = (unsigned char)u;
	p[1] = (unsigned char)(u >> 8);
	p[2] = (unsigned char)(u >> 16);
	p[3] = (unsigned char)(u >> 24);
}

static void put_f32(unsigned char *p, float f)
{
	uint32_t u;
	memcpy(&u, &f, sizeof u);
	put_u32(p, u);
}

static void put_f64(unsigned char *p, double d)
{
	uint64_t u;
	memcpy(&u, &d, sizeof u);
	put_u32(p, (uint32_t)u);
	put_u32(p + 4, (uint32_t)(u >> 32));
}

static int fits_float(double x)
{
	return isfinite(x) && fabs(x) <= (double)FLT_MAX;
}

static int finite_v(fc_vec3 p)
{
	return isfinite(p.x) && isfinite(p.y) && isfinite(p.z);
}

/* ---------------------------------------------------------------- STL */

fc_status fc_stl_write(const fc_mesh *m, const char *path, const char *header)
{
	FC_CHECK(path, FC_ERR_ARG, "fc_stl_write: path is NULL");
	FC_TRY(fc_mesh_validate(m, path));
	/* The header goes out as given (cut at 80 bytes). One that begins
	 * with "solid" reads back here, but fools some other readers into
	 * taking the file for ASCII. */
	unsigned char head[84] = {0};
	if (!header)
		header = "fruitcool binary STL";
	size_t hn = strlen(header);
	memcpy(head, header, hn < 80 ? hn : 80);
	put_u32(head + 80, (uint32_t)m->nt);

	fc_file f;
	FC_TRY(fc_file_open(&f, path, 1));
	fc_status st = FC_OK;
	unsigned char rec[50];
	FC_CHECK_GOTO(st, fwrite(head, 1, 84, f.fp) == 84, FC_ERR_IO, fail,
	              "%s: write failed", path);
	memset(rec, 0, sizeof rec);
	for (int i = 0; i < m->nt; i++) {
		const int32_t *t = m->t + 3 * (size_t)i;
		fc_vec3 n = fc_mesh_tri_normal(m, i);
		put_f32(rec, (float)n.x);
		put_f32(rec + 4, (float)n.y);
		put_f32(rec + 8, (float)n.z);
		for (int k = 0; k < 3; k++) {
			fc_vec3 p = m->v[t[k]];
			FC_CHECK_GOTO(st,
			              fits_float(p.x) && fits_float(p.y) &&
			                      fits_float(p.z),
			              FC_ERR_ARG, fail,
			              "%s: triangle %d: vertex (%g, %g, %g) does "
			              "not fit in single precision",
			              path, i, p.x, p.y, p.z);
			put_f32(rec + 12 + 12 * k, (float)p.x);
			put_f32(rec + 16 + 12 * k, (float)p.y);
			put_f32(rec + 20 + 12 * k, (float)p.z);
		}
		FC_CHECK_GOTO(st, fwrite(rec, 1, 50, f.fp) == 50, FC_ERR_IO,
		              fail, "%s: write failed", path);
	}
	FC_TRY(fc_file_commit(&f));
	return FC_OK;
fail:
	fc_file_abort(&f);
	return st;
}

fc_status fc_stl_write_ascii(const fc_mesh *m, const char *path,
                             const char *name)
{
	FC_CHECK(path, FC_ERR_ARG, "fc_stl_write_ascii: path is NULL");
	FC_TRY(fc_mesh_validate(m, path));
	/* The name ends at the line's end: keep it on one line. */
	char nm[128];
	snprintf(nm, sizeof nm, "%s", name ? name : "fruitcool");
	for (char *c = nm; *c; c++)
		if ((unsigned char)*c < 0x20 || *c == 0x7f)
			*c = '_';

	fc_file f;
	FC_TRY(fc_file_open(&f, path, 0));
	fc_status st = FC_OK;
	fprintf(f.fp, "solid %s\n", nm);
	for (int i = 0; i < m->nt; i++) {
		const int32_t *t = m->t + 3 * (size_t)i;
		fc_vec3 n = fc_mesh_tri_normal(m, i);
		fprintf(f.fp, "  facet normal %.9g %.9g %.9g\n    outer loop\n",
		        n.x, n.y, n.z);
		for (int k = 0; k < 3; k++) {
			fc_vec3 p = m->v[t[k]];
			FC_CHECK_GOTO(st, finite_v(p), FC_ERR_ARG, fail,
			              "%s: triangle %d: non-finite vertex", path,
			              i);
			/* 17 digits: the read gives back the same doubles, so
			 * welding and topology survive the round trip. */
			fprintf(f.fp, "      vertex %.17g %.17g %.17g\n", p.x, p.y,
			        p.z);
		}
		fputs("    endloop\n  endfacet\n", f.fp);
	}
	fprintf(f.fp, "endsolid %s\n", nm);
	FC_TRY(fc_file_commit(&f));
	return FC_OK;
fail:
	fc_file_abort(&f);
	return st;
}

/* ---------------------------------------------------------------- OBJ */

fc_status fc_obj_write(const fc_mesh *m, const char *path)
{
	FC_CHECK(path, FC_ERR_ARG, "fc_obj_write: path is NULL");
	FC_TRY(fc_mesh_validate(m, path));
	fc_file f;
	FC_TRY(fc_file_open(&f, path, 0));
	fc_status st = FC_OK;
	fprintf(f.fp, "# fruitcool %s: %d vertices, %d triangles\n",
	        fc_version(), m->nv, m->nt);
	for (int i = 0; i < m->nv; i++) {
		fc_vec3 p = m->v[i];
		FC_CHECK_GOTO(st, finite_v(p), FC_ERR_ARG, fail,
		              "%s: vertex %d is not finite", path, i);
		fprintf(f.fp, "v %.17g %.17g %.17g\n", p.x, p.y, p.z);
	}
	/* OBJ counts vertices from 1. */
	for (size_t i = 0; i < (size_t)m->nt; i++)
		fprintf(f.fp, "f %ld %ld %ld\n", (long)m->t[3 * i] + 1,
		        (long)m->t[3 * i + 1] + 1, (long)m->t[3 * i + 2] + 1);
	FC_TRY(fc_file_commit(&f));
	return FC_OK;
fail:
	fc_file_abort(&f);
	return st;
}

/* ---------------------------------------------------------------- PLY */

fc_status fc_ply_write(const fc_mesh *m, const char *path)
{
	FC_CHECK(path, FC_ERR_ARG, "fc_ply_write: path is NULL");
	FC_TRY(fc_mesh_validate(m, path));
	fc_file f;
	FC_TRY(fc_file_open(&f, path, 1));
	fc_status st = FC_OK;
	/* Doubles rather than floats: PLY allows them and nothing is lost. */
	fprintf(f.fp,
	        "ply\nformat binary_little_endian 1.0\ncomment fruitcool %s\n"
	        "element vertex %d\nproperty double x\nproperty double y\n"
	        "property double z\nelement face %d\n"
	        "property list uchar int vertex_indices\nend_header\n",
	        fc_version(), m->nv, m->nt);
	unsigned char buf[24];
	for (int i = 0; i < m->nv; i++) {
		put_f64(buf, m->v[i].x);
		put_f64(buf + 8, m->v[i].y);
		put_f64(buf + 16, m->v[i].z);
		FC_CHECK_GOTO(st, fwrite(buf, 1, 24, f.fp) == 24, FC_ERR_IO, fail,
		              "%s: write failed", path);
	}
	for (size_t i = 0; i < (size_t)m->nt; i++) {
		buf[0] = 3;
		for (int k = 0; k < 3; k++)
			put_u32(buf + 1 + 4 * k, (uint32_t)m->t[3 * i + (size_t)k]);
		FC_CHECK_GOTO(st, fwrite(buf, 1, 13, f.fp) == 13, FC_ERR_IO, fail,
		              "%s: write failed", path);
	}
	FC_TRY(fc_file_commit(&f));
	return FC_OK;
fail:
	fc_file_abort(&f);
	return st;
}

static void vtk_arrays(FILE *o, const fc_vtk_array *a, int na, int n)
{
	for (int k = 0; k < na; k++) {
		fprintf(o, "<DataArray type=\"Float64\" Name=\"%s\" "
		           "NumberOfComponents=\"%d\" format=\"ascii\">\n",
		        a[k].name, a[k].ncomp);
		for (int i = 0; i < n * a[k].ncomp; i++)
			fprintf(o, "%.9g%c", a[k].data[i], (i + 1) % 9 ? ' ' : '\n');
		fprintf(o, "\n</DataArray>\n");
	}
}

fc_status fc_vtp_write(const fc_mesh *m, const char *path,
                       const fc_vtk_array *cell, int ncell,
                       const fc_vtk_array *point, int npoint)
{
	fc_file f;
	FC_TRY(fc_file_open(&f, path, 0));
	FILE *o = f.fp;
	fprintf(o, "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" "
	           "version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n"
	           "<Piece NumberOfPoints=\"%d\" NumberOfPolys=\"%d\">\n",
	        m->nv, m->nt);
	fprintf(o, "<Points>\n<DataArray type=\"Float64\" "
	           "NumberOfComponents=\"3\" format=\"ascii\">\n");
	for (int i = 0; i < m->nv; i++)
		fprintf(o, "%.9g %.9g %.9g\n", m->v[i].x, m->v[i].y, m->v[i].z);
	fprintf(o, "</DataArray>\n</Points>\n<Polys>\n<DataArray type=\"Int32\" "
	           "Name=\"connectivity\" format=\"ascii\">\n");
	for (int t = 0; t < m->nt; t++)
		fprintf(o, "%d %d %d\n", m->t[3 * t], m->t[3 * t + 1], m->t[3 * t + 2]);
	fprintf(o, "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" "
	           "format=\"ascii\">\n");
	for (int t = 0; t < m->nt; t++)
		fprintf(o, "%d%c", 3 * (t + 1), (t + 1) % 16 ? ' ' : '\n');
	fprintf(o, "\n</DataArray>\n</Polys>\n");
	if (ncell) {
		fprintf(o, "<CellData>\n");
		vtk_arrays(o, cell, ncell, m->nt);
		fprintf(o, "</CellData>\n");
	}
	if (npoint) {
		fprintf(o, "<PointData>\n");
		vtk_arrays(o, point, npoint, m->nv);
		fprintf(o, "</PointData>\n");
	}
	fprintf(o, "</Piece>\n</PolyData>\n</VTKFile>\n");
	FC_TRY(fc_file_commit(&f));
	return FC_OK;
}
