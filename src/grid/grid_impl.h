/* Private declarations of the grid module: the parallel context. */
#ifndef FC_GRID_IMPL_H
#define FC_GRID_IMPL_H

#include "fruitcool/grid.h"

#ifdef FC_HAVE_MPI
#include <mpi.h>
#endif

/* What only the grid module (and flow's hypre wrapper) sees. */
struct fc_grid_par {
#ifdef FC_HAVE_MPI
	MPI_Comm comm; /* Cartesian communicator (MPI_COMM_NULL: inactive) */
#endif
	double *gnodes[3]; /* global node coordinates, gn[a] + 1 values */
	uint64_t node_hash; /* hash of the global node coordinates */
	double *buf;       /* halo send/receive buffers */
	size_t nbuf;       /* doubles in buf (send + receive halves) */
};

/* The grid's communicator as an opaque pointer to an MPI_Comm (for the
 * hypre wrapper); NULL without MPI or on an inactive rank. */
void *fc_grid_comm_ptr(const fc_grid *g);

/* Gather `n` ints from every rank of the grid to rank 0 (`all` has
 * n * nranks entries on rank 0, may be NULL elsewhere). */
void fc_grid_gather_int(const fc_grid *g, const int *mine, int n, int *all);


/* Parallel set-up (par.c): communicator, rank, neighbours; and its undoing. */
fc_status fc_grid_par_setup(fc_grid *g, const fc_grid_opts *o);
void fc_grid_par_free(fc_grid *g);

/* Global extents of a field at `loc`. */
static inline void fc_grid_global_extent(const fc_grid *g, fc_grid_loc loc,
                                         int e[3])
{
	for (int a = 0; a < 3; a++)
		e[a] = g->gn[a] + ((int)loc == a ? 1 : 0);
}

#endif
