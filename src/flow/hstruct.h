/* A hypre Struct system on a flow's cells: the grid of this rank's box,
 * a stencil, a matrix and two vectors. The pressure (pressure.c, a
 * symmetric 4-entry stencil) and the scalars (hscalar.c, 7 entries) each
 * keep one. Only in builds with hypre. */
#ifndef FC_FLOW_HSTRUCT_H
#define FC_FLOW_HSTRUCT_H

#include "flow/flow_impl.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstrict-prototypes"
#include <HYPRE_struct_ls.h>
#pragma GCC diagnostic pop

#include <mpi.h>

typedef struct fc_hstruct {
	MPI_Comm comm;
	HYPRE_StructGrid grid;
	HYPRE_StructStencil stencil;
	HYPRE_StructMatrix A;
	HYPRE_StructVector bv, xv;
	/* this rank's cells and the extents of a flow array (ghosts
	 * included), in global indices */
	HYPRE_Int ilo[3], ihi[3], vlo[3], vhi[3];
} fc_hstruct;

/* The system on g's cells with the nent stencil offsets offs (the centre
 * first); symmetric: hypre stores one triangle. */
void fc_hstruct_create(const fc_grid *g, int nent, HYPRE_Int offs[][3],
                       int symmetric, fc_hstruct *h);
void fc_hstruct_destroy(fc_hstruct *h);
/* Stencil entry e of the matrix from a flow array (then assemble). */
void fc_hstruct_set_entry(fc_hstruct *h, HYPRE_Int e, double *vals);
/* A vector from / into a flow array (cells only are written back). */
void fc_hstruct_set_vector(fc_hstruct *h, HYPRE_StructVector v, double *x);
void fc_hstruct_get_vector(fc_hstruct *h, HYPRE_StructVector v, double *x);
/* The V-cycle shared by every use: Galerkin coarse operators, one pre-
 * and one post-relaxation of the given kind (1 weighted Jacobi, 2
 * red-black Gauss-Seidel), relaxation skipped where it does not pay. */
void fc_hstruct_pfmg_options(HYPRE_StructSolver s, int relax);

#endif
