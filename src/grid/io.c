/* Grid files: VTK XML rectilinear grids and decomposition-free state files. */
#include "grid/grid_impl.h"

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ------------------------------------------------------------------ VTK */

/* Write one raw appended block: a UInt64 byte count and the data. */
static int put_block(FILE *f, const void *data, uint64_t nbytes)
{
	return fwrite(&nbytes, sizeof nbytes, 1, f) == 1 &&
	       (nbytes == 0 || fwrite(data, 1, nbytes, f) == nbytes);
}

static fc_status write_piece(const fc_grid *g, const char *path,
                             const fc_grid_vtk_field *fl, int nf)
{
	const int *n = g->n, *o = g->off;
	size_t ncell = fc_grid_cells(g);
	fc_file f;
	FC_TRY(fc_file_open(&f, path, 1));
	FILE *fp = f.fp;
	fprintf(fp, "<?xml version=\"1.0\"?>\n"
	            "<VTKFile type=\"RectilinearGrid\" version=\"1.0\" "
	            "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
	            "<RectilinearGrid WholeExtent=\"0 %d 0 %d 0 %d\">\n"
	            "<Piece Extent=\"%d %d %d %d %d %d\">\n<CellData>\n",
	        g->gn[0], g->gn[1], g->gn[2], o[0], o[0] + n[0], o[1],
	        o[1] + n[1], o[2], o[2] + n[2]);
	uint64_t offset = 0;
	for (int q = 0; q < nf; q++) {
		fprintf(fp, "<DataArray type=\"Float64\" Name=\"%s\" "
		            "NumberOfComponents=\"%d\" format=\"appended\" "
		            "offset=\"%" PRIu64 "\"/>\n",
		        fl[q].name, fl[q].ncomp, offset);
		offset += 8 + (uint64_t)ncell * 8 * (uint64_t)fl[q].ncomp;
	}
	fprintf(fp, "</CellData>\n<Coordinates>\n");
	for (int a = 0; a < 3; a++) {
		fprintf(fp, "<DataArray type=\"Float64\" Name=\"%c\" "
		            "format=\"appended\" offset=\"%" PRIu64 "\"/>\n",
		        'x' + a, offset);
		offset += 8 + (uint64_t)(n[a] + 1) * 8;
	}
	fprintf(fp, "</Coordinates>\n</Piece>\n</RectilinearGrid>\n"
	            "<AppendedData encoding=\"raw\">\n_");
	double *buf = fc_malloc(3 * ncell + 1, sizeof(double));
	if (!buf) {
		fc_file_abort(&f);
		return FC_FAIL(FC_ERR_NOMEM, "%s: out of memory", path);
	}
	int ok = 1;
	for (int q = 0; q < nf && ok; q++) {
		int nc = fl[q].ncomp;
		size_t m = 0;
		for (int k = 0; k < n[2]; k++)
			for (int j = 0; j < n[1]; j++)
				for (int i = 0; i < n[0]; i++) {
					size_t id = FC_IDX_RAW(g, i, j, k);
					for (int c = 0; c < nc; c++)
						buf[m++] = fl[q].v[c][id];
				}
		ok = put_block(fp, buf, (uint64_t)m * 8);
	}
	for (int a = 0; a < 3 && ok; a++)
		ok = put_block(fp, g->x[a], (uint64_t)(n[a] + 1) * 8);
	fc_free(buf);
	if (ok)
		ok = fprintf(fp, "\n</AppendedData>\n</VTKFile>\n") > 0;
	if (!ok) {
		fc_file_abort(&f);
		return FC_FAIL(FC_ERR_IO, "%s: write failed: %s", path,
		               strerror(errno));
	}
	return fc_file_commit(&f);
}

static fc_status write_index(const fc_grid *g, const char *dir,
                             const char *base, const fc_grid_vtk_field *fl,
                             int nf, const int *ext)
{
	char path[4096];
	char name[512];
	snprintf(name, sizeof name, "%s.pvtr", base);
	FC_TRY(fc_path_join(path, sizeof path, dir, name));
	fc_file f;
	FC_TRY(fc_file_open(&f, path, 0));
	FILE *fp = f.fp;
	fprintf(fp, "<?xml version=\"1.0\"?>\n"
	            "<VTKFile type=\"PRectilinearGrid\" version=\"1.0\" "
	            "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
	            "<PRectilinearGrid WholeExtent=\"0 %d 0 %d 0 %d\" "
	            "GhostLevel=\"0\">\n<PCellData>\n",
	        g->gn[0], g->gn[1], g->gn[2]);
	for (int q = 0; q < nf; q++)
		fprintf(fp, "<PDataArray type=\"Float64\" Name=\"%s\" "
		            "NumberOfComponents=\"%d\"/>\n",
		        fl[q].name, fl[q].ncomp);
	fprintf(fp, "</PCellData>\n<PCoordinates>\n"
	            "<PDataArray type=\"Float64\" Name=\"x\"/>\n"
	            "<PDataArray type=\"Float64\" Name=\"y\"/>\n"
	            "<PDataArray type=\"Float64\" Name=\"z\"/>\n"
	            "</PCoordinates>\n");
	for (int r = 0; r < g->nranks; r++) {
		const int *e = ext + 6 * r;
		fprintf(fp, "<Piece Extent=\"%d %d %d %d %d %d\" "
		            "Source=\"%s_%04d.vtr\"/>\n",
		        e[0], e[1], e[2], e[3], e[4], e[5], base, r);
	}
	fprintf(fp, "</PRectilinearGrid>\n</VTKFile>\n");
	return fc_file_commit(&f);
}

fc_status fc_grid_write_vtk(const fc_grid *g, const char *dir,
                            const char *base, const fc_grid_vtk_field *fl,
                            int nf)
{
	if (!g->active)
		return FC_OK;
	char path[4096], name[512];
	if (g->nranks == 1)
		snprintf(name, sizeof name, "%s.vtr", base);
	else
		snprintf(name, sizeof name, "%s_%04d.vtr", base, g->rank);
	fc_status st = fc_path_join(path, sizeof path, dir, name);
	if (st == FC_OK)
		st = write_piece(g, path, fl, nf);
	int failed = fc_grid_any(g, st != FC_OK);
	if (g->nranks > 1 && !failed) {
		int mine[6] = {g->off[0], g->off[0] + g->n[0], g->off[1],
		               g->off[1] + g->n[1], g->off[2],
		               g->off[2] + g->n[2]};
		int *all = NULL;
		if (g->rank == 0) {
			all = fc_malloc((size_t)6 * g->nranks, sizeof(int));
			if (!all)
				st = FC_FAIL(FC_ERR_NOMEM, "vtk: out of memory");
		}
		if (!fc_grid_any(g, st != FC_OK)) {
			fc_grid_gather_int(g, mine, 6, all);
			if (g->rank == 0)
				st = write_index(g, dir, base, fl, nf, all);
		}
		fc_free(all);
		failed = fc_grid_any(g, st != FC_OK);
	}
	if (failed && st == FC_OK)
		st = FC_FAIL(FC_ERR_IO, "vtk: writing %s failed on another rank",
		             base);
	return st;
}

/* ------------------------------------------------------------------ state files */

#define STATE_MAGIC "fruitcool-state 1\n"

static const char *loc_name(fc_grid_loc l)
{
	switch (l) {
	case FC_LOC_FACE_X: return "face-x";
	case FC_LOC_FACE_Y: return "face-y";
	case FC_LOC_FACE_Z: return "face-z";
	default: return "cell";
	}
}

static int loc_parse(const char *s, fc_grid_loc *l)
{
	static const fc_grid_loc all[4] = {FC_LOC_FACE_X, FC_LOC_FACE_Y,
	                                   FC_LOC_FACE_Z, FC_LOC_CELL};
	for (int i = 0; i < 4; i++)
		if (!strcmp(s, loc_name(all[i]))) {
			*l = all[i];
			return 0;
		}
	return -1;
}

/* Build the header text; returns its length (0 when it does not fit). */
static size_t make_header(const fc_grid *g, const fc_grid_state_field *f,
                          int nf, const char *meta, char *h, size_t nh)
{
	size_t m = 0;
	int w = snprintf(h, nh, STATE_MAGIC "cells %d %d %d\nnodes %016" PRIx64
	                        "\nfields %d\n",
	                 g->gn[0], g->gn[1], g->gn[2], g->par->node_hash, nf);
	if (w < 0 || (size_t)w >= nh)
		return 0;
	m = (size_t)w;
	for (int q = 0; q < nf; q++) {
		w = snprintf(h + m, nh - m, "field %s %s\n", f[q].name,
		             loc_name(f[q].loc));
		if (w < 0 || (size_t)w >= nh - m)
			return 0;
		m += (size_t)w;
	}
	size_t ml = meta ? strlen(meta) : 0;
	w = snprintf(h + m, nh - m, "meta %zu\n%s\ndata\n", ml, meta ? meta : "");
	if (w < 0 || (size_t)w >= nh - m)
		return 0;
	return m + (size_t)w;
}

/* Byte size of a field in the file. */
static uint64_t field_bytes(const fc_grid *g, fc_grid_loc loc)
{
	int e[3];
	fc_grid_global_extent(g, loc, e);
	return (uint64_t)e[0] * (uint64_t)e[1] * (uint64_t)e[2] * 8;
}

/* Move the owned entries of a field between the array and the file at
 * byte `base`: write (dir 0) or read (dir 1), coalescing file-contiguous
 * rows in a buffer. Returns 0 on success. */
static int field_io(const fc_grid *g, int fd, uint64_t base, fc_grid_loc loc,
                    double *v, int dir)
{
	int e[3], lo[3], hi[3];
	fc_grid_global_extent(g, loc, e);
	fc_grid_owned(g, loc, lo, hi);
	int nrow = hi[0] - lo[0];
	size_t cap = (size_t)1 << 20; /* doubles per system call */
	if (cap < (size_t)nrow)
		cap = (size_t)nrow;
	double *buf = NULL;
	if (dir == 0 && !(buf = fc_malloc(cap, sizeof(double))))
		return -1;
	int rc = 0;
	size_t used = 0;
	uint64_t start = 0; /* file offset of buf[0] */
	for (int k = lo[2]; k < hi[2] && !rc; k++)
		for (int j = lo[1]; j < hi[1] && !rc; j++) {
			uint64_t gi = ((uint64_t)(k + g->off[2]) * (uint64_t)e[1] +
			               (uint64_t)(j + g->off[1])) *
			                      (uint64_t)e[0] +
			              (uint64_t)(lo[0] + g->off[0]);
			uint64_t pos = base + gi * 8;
			double *row = v + FC_IDX_RAW(g, lo[0], j, k);
			if (dir == 0) {
				if (used && (pos != start + used * 8 ||
				             used + (size_t)nrow > cap)) {
					ssize_t wr = pwrite(fd, buf, used * 8,
					                    (off_t)start);
					if (wr != (ssize_t)(used * 8))
						rc = -1;
					used = 0;
				}
				if (!used)
					start = pos;
				memcpy(buf + used, row, (size_t)nrow * 8);
				used += (size_t)nrow;
			} else {
				ssize_t rd = pread(fd, row, (size_t)nrow * 8,
				                   (off_t)pos);
				if (rd != (ssize_t)nrow * 8)
					rc = -1;
			}
		}
	if (!rc && dir == 0 && used) {
		ssize_t wr = pwrite(fd, buf, used * 8, (off_t)start);
		if (wr != (ssize_t)(used * 8))
			rc = -1;
	}
	fc_free(buf);
	return rc;
}

fc_status fc_grid_state_write(const fc_grid *g, const char *path,
                              const fc_grid_state_field *f, int nf,
                              const char *meta)
{
	if (!g->active)
		return FC_OK;
	FC_CHECK(!meta || strlen(meta) < 32768, FC_ERR_ARG,
	         "%s: meta text too long", path);
	size_t nh = 65536;
	char *h = fc_malloc(nh, 1);
	FC_CHECK(h, FC_ERR_NOMEM, "%s: out of memory", path);
	size_t hl = make_header(g, f, nf, meta, h, nh);
	if (!hl) {
		fc_free(h);
		return FC_FAIL(FC_ERR_ARG, "%s: header too long", path);
	}
	long pid = (long)getpid();
	fc_grid_bcast(g, &pid, sizeof pid);
	char tmp[4160];
	snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, pid);
	fc_status st = FC_OK;
	int fd = -1;
	if (g->rank == 0) {
		fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0644);
		if (fd < 0 || write(fd, h, hl) != (ssize_t)hl)
			st = FC_FAIL(FC_ERR_IO, "%s: cannot write: %s", tmp,
			             strerror(errno));
	}
	fc_free(h);
	if (fc_grid_any(g, st != FC_OK)) {
		if (fd >= 0)
			close(fd);
		if (g->rank == 0)
			unlink(tmp);
		return st != FC_OK ? st :
		       FC_FAIL(FC_ERR_IO, "%s: write failed on rank 0", path);
	}
	if (g->rank != 0) {
		fd = open(tmp, O_WRONLY);
		if (fd < 0)
			st = FC_FAIL(FC_ERR_IO, "%s: cannot open: %s", tmp,
			             strerror(errno));
	}
	uint64_t base = hl;
	for (int q = 0; q < nf && st == FC_OK; q++) {
		if (field_io(g, fd, base, f[q].loc, f[q].v, 0))
			st = FC_FAIL(FC_ERR_IO, "%s: writing field %s failed: %s",
			             tmp, f[q].name, strerror(errno));
		base += field_bytes(g, f[q].loc);
	}
	if (fd >= 0 && close(fd) != 0 && st == FC_OK)
		st = FC_FAIL(FC_ERR_IO, "%s: close failed: %s", tmp,
		             strerror(errno));
	int failed = fc_grid_any(g, st != FC_OK);
	if (g->rank == 0) {
		if (failed)
			unlink(tmp);
		else if (rename(tmp, path) != 0)
			st = FC_FAIL(FC_ERR_IO, "cannot rename %s to %s: %s", tmp,
			             path, strerror(errno));
	}
	if (fc_grid_any(g, st != FC_OK) && st == FC_OK)
		st = FC_FAIL(FC_ERR_IO, "%s: write failed on another rank", path);
	return st;
}

fc_status fc_grid_state_read(const fc_grid *g, const char *path,
                             const fc_grid_state_field *f, int nf,
                             char *meta, size_t nmeta)
{
	if (!g->active)
		return FC_OK;
	int fd = open(path, O_RDONLY);
	FC_CHECK(fd >= 0, FC_ERR_IO, "%s: cannot open: %s", path,
	         strerror(errno));
	fc_status st = FC_OK;
	size_t cap = 65536;
	char *h = fc_malloc(cap + 1, 1);
	char *names = NULL;
	if (!h) {
		close(fd);
		return FC_FAIL(FC_ERR_NOMEM, "%s: out of memory", path);
	}
	ssize_t got = pread(fd, h, cap, 0);
	if (got < (ssize_t)strlen(STATE_MAGIC) ||
	    memcmp(h, STATE_MAGIC, strlen(STATE_MAGIC))) {
		st = FC_FAIL(FC_ERR_PARSE, "%s: not a fruitcool state file", path);
		goto done;
	}
	h[got] = '\0';
	int gn[3], nfile;
	uint64_t hash;
	char *p = h + strlen(STATE_MAGIC);
	int used = 0;
	if (sscanf(p, "cells %d %d %d\nnodes %" SCNx64 "\nfields %d\n%n", &gn[0],
	           &gn[1], &gn[2], &hash, &nfile, &used) != 5 || nfile < 0 ||
	    nfile > 1000) {
		st = FC_FAIL(FC_ERR_PARSE, "%s: malformed header", path);
		goto done;
	}
	p += used;
	if (gn[0] != g->gn[0] || gn[1] != g->gn[1] || gn[2] != g->gn[2]) {
		st = FC_FAIL(FC_ERR_ARG,
		             "%s: the state is of a %d x %d x %d grid, not of this "
		             "%d x %d x %d one", path, gn[0], gn[1], gn[2],
		             g->gn[0], g->gn[1], g->gn[2]);
		goto done;
	}
	if (hash != g->par->node_hash) {
		st = FC_FAIL(FC_ERR_ARG,
		             "%s: the state's node coordinates differ from this "
		             "grid's (another box or stretching)", path);
		goto done;
	}
	names = fc_malloc((size_t)nfile * 64 + 1, 1);
	fc_grid_loc *locs = fc_malloc((size_t)nfile + 1, sizeof *locs);
	if (!names || !locs) {
		fc_free(locs);
		st = FC_FAIL(FC_ERR_NOMEM, "%s: out of memory", path);
		goto done;
	}
	for (int q = 0; q < nfile; q++) {
		char nm[64], ln[16];
		if (sscanf(p, "field %63s %15s\n%n", nm, ln, &used) != 2 ||
		    loc_parse(ln, &locs[q])) {
			fc_free(locs);
			st = FC_FAIL(FC_ERR_PARSE, "%s: malformed field line %d",
			             path, q + 1);
			goto done;
		}
		snprintf(names + 64 * q, 64, "%s", nm);
		p += used;
	}
	size_t ml;
	if (sscanf(p, "meta %zu\n%n", &ml, &used) != 1 ||
	    (size_t)(p + used - h) + ml + 6 > (size_t)got) {
		fc_free(locs);
		st = FC_FAIL(FC_ERR_PARSE, "%s: malformed meta block", path);
		goto done;
	}
	p += used;
	if (meta && nmeta) {
		size_t c = ml < nmeta - 1 ? ml : nmeta - 1;
		memcpy(meta, p, c);
		meta[c] = '\0';
	}
	p += ml;
	if (strncmp(p, "\ndata\n", 6)) {
		fc_free(locs);
		st = FC_FAIL(FC_ERR_PARSE, "%s: malformed header end", path);
		goto done;
	}
	uint64_t base0 = (uint64_t)(p + 6 - h);
	struct stat sb;
	uint64_t total = base0;
	for (int q = 0; q < nfile; q++)
		total += field_bytes(g, locs[q]);
	if (fstat(fd, &sb) != 0 || (uint64_t)sb.st_size < total) {
		fc_free(locs);
		st = FC_FAIL(FC_ERR_PARSE, "%s: truncated (%lld of %llu bytes)",
		             path, (long long)sb.st_size,
		             (unsigned long long)total);
		goto done;
	}
	for (int want = 0; want < nf && st == FC_OK; want++) {
		uint64_t base = base0;
		int found = 0;
		for (int q = 0; q < nfile; q++) {
			if (!strcmp(names + 64 * q, f[want].name) &&
			    locs[q] == f[want].loc) {
				found = 1;
				if (field_io(g, fd, base, locs[q], f[want].v, 1))
					st = FC_FAIL(FC_ERR_IO,
					             "%s: reading %s failed", path,
					             f[want].name);
				break;
			}
			base += field_bytes(g, locs[q]);
		}
		if (!found && st == FC_OK)
			st = FC_FAIL(FC_ERR_ARG, "%s: no field %s (%s)", path,
			             f[want].name, loc_name(f[want].loc));
	}
	fc_free(locs);
done:
	fc_free(names);
	fc_free(h);
	close(fd);
	if (fc_grid_any(g, st != FC_OK) && st == FC_OK)
		st = FC_FAIL(FC_ERR_IO, "%s: reading failed on another rank", path);
	return st;
}
