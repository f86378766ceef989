// lieverify driver for gonum (gonum.org/v1/gonum, the version go.mod pins): the quaternions of
// num/quat, the rotations of spatial/r3 (r3.Rotation, a quat.Number) and its 3×3 matrices
// (r3.Mat), float64 (gonum's only float type).
//
// Each op calls gonum the way a user would and only moves entries between our flat arrays and
// gonum's types; where the catalogue's op and gonum's function differ by a factor of 2 (S³ Exp
// and Log: gonum's are the quaternion exponential and logarithm, whose vector part is half the
// rotation vector), the driver scales by 2, exactly (see each op's call string):
//
//	S3  exp              quat.Exp(quat.Number{0, φ/2}): exp of the pure quaternion (0, φ/2) is
//	                     the unit quaternion (cos(θ/2), sin(θ/2) φ/θ), our S³ Exp (halving is
//	                     exact unless a component is below 2⁻¹⁰²¹, where the last bit of a
//	                     subnormal may go: an absolute change ≤ 2⁻¹⁰⁷⁵)
//	    log              2 × the vector part of quat.Log(q): Log(q) = (log|q|, atan2(|v|, w)
//	                     v/|v|), so for a unit q with w ≥ 0 its vector part is φ/2 (doubling is
//	                     exact); the real part log|q| is not part of the tangent and is dropped.
//	                     gonum takes no representative: for w < 0 the angle 2 atan2(|v|, w) is
//	                     above π, another branch, which the harness reports as such
//	    compose          quat.Mul(p, q), the Hamilton product
//	    inverse          quat.Inv(q) = conj(q)/|q|²: the conjugate for a unit q (our inverse is
//	                     the conjugate; for a float q of norm 1 ± ε they differ by about 2ε)
//	    act              r3.Rotation(q).Rotate(p): the vector part of q (0, p) q̄
//	    adjoint          r3.Rotation(q).Mat(): R(q), the adjoint of S³ on rotation vectors
//	SO3 from_quaternion  r3.Rotation(q).Mat(), the matrix acting on column vectors
//	    compose          (*r3.Mat).Mul(a, b)
//	    inverse          (*r3.Mat).CloneFrom(a.T()): the transpose (entries moved, not computed)
//	    act              (*r3.Mat).MulVec(p)
//
// Quaternions cross as quat.Number stores them, {Real, Imag, Jmag, Kmag}: (w, x, y, z).
// Not offered: r3.NewRotation(alpha, axis) (an axis–angle constructor: the catalogue has no
// axis–angle op, and S³ Exp through it would need the driver to compute |φ|), quat.Exp and
// quat.Log of non-pure or non-unit quaternions (no catalogue op), SO(3) Exp/Log and
// to_quaternion (gonum has no rotation-matrix logarithm or matrix-to-quaternion conversion).
package main

import (
	"encoding/json"
	"fmt"
	"os"
	"runtime"
	"runtime/debug"
	"strings"

	"gonum.org/v1/gonum/num/quat"
	"gonum.org/v1/gonum/spatial/r3"
)

const gonumPath = "gonum.org/v1/gonum"

func number(x []float64) quat.Number {
	return quat.Number{Real: x[0], Imag: x[1], Jmag: x[2], Kmag: x[3]}
}

func putNumber(q quat.Number, out []float64) {
	out[0], out[1], out[2], out[3] = q.Real, q.Imag, q.Jmag, q.Kmag
}

// mat is an r3.Mat holding a copy of the 9 row-major entries (r3.NewMat keeps its argument).
func mat(x []float64) *r3.Mat {
	return r3.NewMat(append([]float64(nil), x...))
}

func putMat(m *r3.Mat, out []float64) {
	for i := 0; i < 3; i++ {
		for j := 0; j < 3; j++ {
			out[3*i+j] = m.At(i, j)
		}
	}
}

func vec(x []float64) r3.Vec { return r3.Vec{X: x[0], Y: x[1], Z: x[2]} }

func putVec(v r3.Vec, out []float64) { out[0], out[1], out[2] = v.X, v.Y, v.Z }

func s3Exp(in [][]float64, out []float64) error {
	phi := in[0]
	putNumber(quat.Exp(quat.Number{Imag: phi[0] / 2, Jmag: phi[1] / 2, Kmag: phi[2] / 2}), out)
	return nil
}

func s3Log(in [][]float64, out []float64) error {
	l := quat.Log(number(in[0]))
	out[0], out[1], out[2] = 2*l.Imag, 2*l.Jmag, 2*l.Kmag
	return nil
}

func s3Compose(in [][]float64, out []float64) error {
	putNumber(quat.Mul(number(in[0]), number(in[1])), out)
	return nil
}

func s3Inverse(in [][]float64, out []float64) error {
	putNumber(quat.Inv(number(in[0])), out)
	return nil
}

func s3Act(in [][]float64, out []float64) error {
	putVec(r3.Rotation(number(in[0])).Rotate(vec(in[1])), out)
	return nil
}

func s3FromAxisAngle(in [][]float64, out []float64) error {
	putNumber(quat.Number(r3.NewRotation(in[1][0], vec(in[0]))), out)
	return nil
}

func rotationMat(in [][]float64, out []float64) error {
	putMat(r3.Rotation(number(in[0])).Mat(), out)
	return nil
}

func so3Compose(in [][]float64, out []float64) error {
	var m r3.Mat
	m.Mul(mat(in[0]), mat(in[1]))
	putMat(&m, out)
	return nil
}

func so3Inverse(in [][]float64, out []float64) error {
	var m r3.Mat
	m.CloneFrom(mat(in[0]).T())
	putMat(&m, out)
	return nil
}

func so3Act(in [][]float64, out []float64) error {
	putVec(mat(in[0]).MulVec(vec(in[1])), out)
	return nil
}

var ops = []op{
	{"S3", "exp", []int{3}, 4, "quat.Exp(quat.Number{Imag: φ[0]/2, Jmag: φ[1]/2, Kmag: φ[2]/2})", s3Exp},
	{"S3", "log", []int{4}, 3, "2 × (Imag, Jmag, Kmag) of quat.Log(q)", s3Log},
	{"S3", "compose", []int{4, 4}, 4, "quat.Mul(p, q)", s3Compose},
	{"S3", "inverse", []int{4}, 4, "quat.Inv(q)", s3Inverse},
	{"S3", "act", []int{4, 3}, 3, "r3.Rotation(q).Rotate(p)", s3Act},
	{"S3", "adjoint", []int{4}, 9, "r3.Rotation(q).Mat()", rotationMat},
	{"S3", "from_axis_angle", []int{3, 1}, 4, "r3.NewRotation(θ, u)", s3FromAxisAngle},
	{"SO3", "from_quaternion", []int{4}, 9, "r3.Rotation(q).Mat()", rotationMat},
	{"SO3", "compose", []int{9, 9}, 9, "(*r3.Mat).Mul(a, b)", so3Compose},
	{"SO3", "inverse", []int{9}, 9, "(*r3.Mat).CloneFrom(a.T())", so3Inverse},
	{"SO3", "act", []int{9, 3}, 3, "a.MulVec(p)", so3Act},
}

// buildRecord is what --build-info prints and the report records: the Go toolchain, the gonum
// version compiled in, and the build settings the go command stamped into the binary.
func buildRecord() map[string]any {
	record := map[string]any{"go": runtime.Version(), "gonum": "unknown",
		"make": "make -C verify/drivers/go"}
	info, ok := debug.ReadBuildInfo()
	if !ok {
		return record
	}
	for _, dep := range info.Deps {
		if dep.Path == gonumPath {
			record["gonum"] = dep.Version
			if dep.Replace != nil {
				record["gonum"] = dep.Version + " => " + dep.Replace.Path + " " + dep.Replace.Version
			}
		}
	}
	var settings []string
	for _, s := range info.Settings {
		switch s.Key {
		case "-compiler", "-trimpath", "-tags", "-gcflags", "CGO_ENABLED", "GOARCH", "GOOS",
			"GOAMD64", "GOARM64":
			settings = append(settings, s.Key+"="+s.Value)
		}
	}
	// GOAMD64=v1 (the default) has no FMA: the gc compiler fuses x*y+z only from v3 up.
	record["settings"] = strings.Join(settings, " ")
	return record
}

func gonumTarget() *target {
	record := buildRecord()
	version := strings.TrimPrefix(record["gonum"].(string), "v")
	return &target{
		name:    "gonum",
		version: version,
		description: "gonum " + version + " (gonum.org/v1/gonum), float64: num/quat Exp, Log, " +
			"Mul, Inv as S3 exp, log, compose, inverse (Exp of (0, φ/2), 2 × the vector part " +
			"of Log); spatial/r3 Rotation Rotate and Mat (S3 act and adjoint, SO3 " +
			"from_quaternion); r3.NewRotation (S3 from_axis_angle); r3.Mat Mul, T, MulVec (SO3 " +
			"compose, inverse, act)",
		// wxyz: quat.Number is {Real, Imag, Jmag, Kmag} and r3.Rotation is a quat.Number.
		// The other fields do not apply (no SE(3), no Sim(3)): the defaults.
		convention: map[string]string{"tangent_order": "phi_rho", "quaternion_order": "wxyz",
			"sim3_matrix": "R_t_sinv", "rotation_form": "matrix"},
		dtypes: []string{"float64"},
		ops:    ops,
		build:  record,
	}
}

func main() {
	t := gonumTarget()
	switch {
	case len(os.Args) == 1:
		os.Exit(serve(t))
	case len(os.Args) == 2 && os.Args[1] == "--build-info":
		text, _ := json.Marshal(t.build)
		fmt.Println(string(text))
	default:
		fmt.Fprintf(os.Stderr, "usage: %s [--build-info]\nServe the target '%s' over "+
			"stdin/stdout (verify/worker/PROTOCOL.md); --build-info prints the build as JSON.\n",
			os.Args[0], t.name)
		os.Exit(2)
	}
}
