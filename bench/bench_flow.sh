#!/bin/sh
# fruitcool against OpenFOAM's simpleFoam, side by side, on the same case:
# laminar developing flow in a square duct (Re 100 on the side), the same
# uniform grid of cubes (default 250 x 64 x 64 = 1 024 000 cells), SIMPLEC
# (simpleFoam: consistent yes), under-relaxation 0.9 on momentum, bounded
# second-order convection (limited linear in both), a multigrid pressure
# solve to a relative 0.05 per iteration, both stopped when every
# normalised residual is below 1e-5 (OpenFOAM's residualControl on p and U;
# fruitcool's momentum residuals use the same normalisation, its continuity
# residual is the mass imbalance), both on 2 MPI ranks with one thread
# each. Prints cells, iterations, wall and CPU time, microseconds per
# cell-iteration and memory per cell for both, the pressure drop and the
# mean kinetic energy of both solutions (to show they are the same
# solution), then the kernel bandwidths of bench_flow against a STREAM-like
# triad on this machine. Skips OpenFOAM with a message when it is absent.
#
# usage: sh bench/bench_flow.sh [BUILD_DIR]
# environment: FC_BENCH_NX, FC_BENCH_NY (= NZ), FC_BENCH_MAXIT (1000),
#              FC_BENCH_TOL (1e-5), FC_BENCH_KEEP=1 keeps the work folder.
set -eu
build=$(cd "${1:-build}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
bin=$build/fruitcool
cores=$(nproc --all)
[ -x "$bin" ] || { echo "bench_flow.sh: no $bin (build first)" >&2; exit 1; }
nx=${FC_BENCH_NX:-250}
ny=${FC_BENCH_NY:-64}
maxit=${FC_BENCH_MAXIT:-1000}
tol=${FC_BENCH_TOL:-1e-5}
# a square duct of side 1 and cubic cells
lx=$(awk "BEGIN { printf \"%.10g\", $nx / $ny }")
cells=$((nx * ny * ny))
work=$(mktemp -d)
[ "${FC_BENCH_KEEP:-0}" = 1 ] || trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
have_mpi=0
command -v mpirun > /dev/null 2>&1 && have_mpi=1
# run_timed FILE CMD...: wall, user, system seconds and peak KB into FILE
run_timed() {
	out=$1
	shift
	if [ -x /usr/bin/time ]; then
		/usr/bin/time -f "%e %U %S %M" -o "$out" "$@"
	else
		"$@"
	fi
}
# a wrapper that times each MPI rank into time.RANK
rank_wrapper() {
	cat > rank.sh <<EOF
#!/bin/sh
r=\${OMPI_COMM_WORLD_RANK:-0}
if [ -x /usr/bin/time ]; then
	exec /usr/bin/time -f "%e %U %S %M" -o time.\$r "\$@"
fi
exec "\$@"
EOF
	chmod +x rank.sh
}

echo "# bench_flow.sh: $(date -u +%Y-%m-%dT%H:%MZ), $cores cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "# duct ${nx} x ${ny} x ${ny} = $cells cells, Re 100, tolerance $tol, at most $maxit iterations"

# ---------------------------------------------------------------- fruitcool
mkdir -p "$work/fc"
cat > "$work/fc/duct.ini" <<EOF
[grid]
nx = $nx
ny = $ny
nz = $ny
lx = $lx
ly = 1
lz = 1
[flow]
density = 1
viscosity = 0.01
bc_xlo = inlet 1
bc_xhi = outlet 0
bc_ylo = wall
bc_yhi = wall
bc_zlo = wall
bc_zhi = wall
scheme = limited-linear
algorithm = simplec
relax_u = 0.9
momentum_sweeps = 4
pressure_rtol = 0.05
tol = $tol
monitor_tol = 1
max_iter = $maxit
restart_every = 0
EOF
cd "$work/fc"
if [ "$have_mpi" = 1 ]; then
	ranks=2
	rank_wrapper
	t0=$(date +%s.%N)
	mpirun --bind-to none -np 2 ./rank.sh "$bin" -q flow duct.ini --out out > summary.txt 2> err.txt || { cat err.txt >&2; exit 1; }
	t1=$(date +%s.%N)
else
	ranks=1
	export OMP_NUM_THREADS=2
	t0=$(date +%s.%N)
	run_timed time.0 "$bin" -q flow duct.ini --out out > summary.txt 2> err.txt || { cat err.txt >&2; exit 1; }
	t1=$(date +%s.%N)
	export OMP_NUM_THREADS=1
fi
fc_iter=$(awk '$1 == "iterations" { print $2 }' summary.txt)
fc_conv=$(awk '$1 == "converged" { print $2 }' summary.txt)
fc_wall=$(awk '$1 == "wall_s" { print $2 }' summary.txt)
fc_dp=$(awk '$1 == "dp_x_Pa" { print $2 }' summary.txt)
fc_ke=$(tail -1 out/residuals.tsv | cut -f7)
fc_res=$(tail -1 out/residuals.tsv | awk '{ printf "u %.2e v %.2e w %.2e mass %.2e", $2, $3, $4, $5 }')
fc_cpu=$(cat time.* 2>/dev/null | awk '{ s += $2 + $3 } END { printf "%.1f", s }')
fc_mem=$(cat time.* 2>/dev/null | awk -v c=$cells '{ s += $4 } END { printf "%.0f", s * 1024 / c }')
fc_us=$(awk -v w=$fc_wall -v c=$cells -v n=$fc_iter 'BEGIN { printf "%.4f", w * 1e6 / (c * n) }')

# ---------------------------------------------------------------- OpenFOAM
of_ok=0
if command -v simpleFoam > /dev/null 2>&1 && command -v blockMesh > /dev/null 2>&1; then
	of_ok=1
	export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
	mkdir -p "$work/of"
	cp -r "$here/openfoam-duct/0" "$here/openfoam-duct/constant" "$here/openfoam-duct/system" "$work/of/"
	cd "$work/of"
	sed -i "s/@NX@/$nx/; s/@NY@/$ny/; s/@NZ@/$ny/; s/@LX@/$lx/g" system/blockMeshDict
	sed -i "s/@MAXIT@/$maxit/; s/writeInterval   100000;/writeInterval   $maxit;/" system/controlDict
	sed -i "s/@TOL@/$tol/g" system/fvSolution
	blockMesh > blockMesh.log 2>&1 || { tail blockMesh.log >&2; exit 1; }
	if [ "$have_mpi" = 1 ]; then
		decomposePar > decomposePar.log 2>&1 || { tail decomposePar.log >&2; exit 1; }
		rank_wrapper
		t2=$(date +%s.%N)
		mpirun --bind-to none -np 2 ./rank.sh simpleFoam -parallel > simpleFoam.log 2>&1 || { tail simpleFoam.log >&2; exit 1; }
		t3=$(date +%s.%N)
		reconstructPar -latestTime > reconstructPar.log 2>&1 || { tail reconstructPar.log >&2; exit 1; }
	else
		t2=$(date +%s.%N)
		run_timed time.0 simpleFoam > simpleFoam.log 2>&1 || { tail simpleFoam.log >&2; exit 1; }
		t3=$(date +%s.%N)
	fi
	of_iter=$(grep -c '^Time = ' simpleFoam.log)
	of_conv=no
	grep -q "SIMPLE solution converged" simpleFoam.log && of_conv=yes
	of_wall=$(awk -v a=$t2 -v b=$t3 'BEGIN { printf "%.2f", b - a }')
	of_cpu=$(cat time.* 2>/dev/null | awk '{ s += $2 + $3 } END { printf "%.1f", s }')
	of_mem=$(cat time.* 2>/dev/null | awk -v c=$cells '{ s += $4 } END { printf "%.0f", s * 1024 / c }')
	of_us=$(awk -v w=$of_wall -v c=$cells -v n=$of_iter 'BEGIN { printf "%.4f", w * 1e6 / (c * n) }')
	last=$(ls -d [0-9]* | sort -g | tail -1)
	# inlet pressure: the mean over the first layer of cells (x fastest)
	of_dp=$(awk -v nx=$nx 'f == 2 && /^\)/ { exit } f == 2 { if (q % nx == 0) { s += $1; m++ } q++ }
		f == 1 && /^\(/ { f = 2 } /^internalField/ { f = 1 } END { printf "%.6g", s / m }' "$last/p")
	of_ke=$(awk 'f == 2 && /^\)/ { exit } f == 2 { gsub(/[()]/, ""); s += 0.5 * ($1 * $1 + $2 * $2 + $3 * $3); m++ }
		f == 1 && /^\(/ { f = 2 } /^internalField/ { f = 1 } END { printf "%.10g", s / m }' "$last/U")
	of_res=$(grep -E "Solving for (Ux|Uy|Uz|p)," simpleFoam.log | tail -4 | \
		sed 's/.*Solving for \([A-Za-z]*\), Initial residual = \([^,]*\),.*/\1 \2/' | \
		awk '{ printf "%s %.2e ", $1, $2 }')
fi

# ---------------------------------------------------------------- report
echo
printf "code\tranks\tcells\titerations\tconverged\twall_s\tcpu_s\tus_per_cell_iter\tmem_bytes_per_cell\tdp_Pa\tmean_ke\n"
printf "fruitcool\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n" $ranks $cells $fc_iter $fc_conv $fc_wall $fc_cpu $fc_us $fc_mem $fc_dp $fc_ke
if [ "$of_ok" = 1 ]; then
	printf "simpleFoam\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n" $ranks $cells $of_iter $of_conv $of_wall $of_cpu $of_us $of_mem $of_dp $of_ke
	echo
	awk -v a=$of_wall -v b=$fc_wall -v c=$of_us -v d=$fc_us -v e=$of_dp -v f=$fc_dp -v g=$of_ke -v h=$fc_ke 'BEGIN {
		printf "speed-up to the converged solution (wall): %.1fx\n", a / b
		printf "speed-up per cell-iteration:               %.1fx\n", c / d
		printf "pressure drop, fruitcool vs simpleFoam:    %+.2f %%\n", 100 * (f - e) / e
		printf "mean kinetic energy, fruitcool vs simple:  %+.2f %%\n", 100 * (h - g) / g }'
	echo "final residuals: fruitcool $fc_res; simpleFoam $of_res"
else
	echo "simpleFoam\t(skipped: OpenFOAM is not installed; apt-get install openfoam)"
	echo "final residuals: fruitcool $fc_res"
fi

# ---------------------------------------------------------------- kernels
echo
echo "# kernels of fruitcool (bench_flow: 100^3 cavity, 10 iterations, 1 rank, $cores threads) against STREAM"
if [ -x "$build/bench/bench_flow" ]; then
	OMP_NUM_THREADS=$cores "$build/bench/bench_flow" "$work" 100 10
else
	echo "(no $build/bench/bench_flow)"
fi
