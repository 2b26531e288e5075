(** * Common: points, vectors and the clocking angle

    Shared definitions for the viewinv Coq development, a companion to
    McKee, Derksen and Christian, "View Invariants for Three-Dimensional
    Points with Constrained Observer Motion", JGCD (2022),
    doi:10.2514/1.G006793.  Everything is over Coq's standard real numbers
    (library [Reals]); proofs use [ring], [field], [lra] and [nra] only. *)

From Coq Require Import Reals Lra Psatz List.
Open Scope R_scope.

(** A point or a vector of R^3, as a triple [(x, y, z)]. *)
Definition point := (R * R * R)%type.

Definition px (p : point) : R := fst (fst p).
Definition py (p : point) : R := snd (fst p).
Definition pz (p : point) : R := snd p.

Definition vadd (a b : point) : point := (px a + px b, py a + py b, pz a + pz b).
Definition vsub (a b : point) : point := (px a - px b, py a - py b, pz a - pz b).
Definition vscale (s : R) (a : point) : point := (s * px a, s * py a, s * pz a).
Definition dot (a b : point) : R := px a * px b + py a * py b + pz a * pz b.
Definition cross (a b : point) : point :=
  (py a * pz b - pz a * py b, pz a * px b - px a * pz b, px a * py b - py a * px b).

(** The unit vectors [i], [j], [k] of the paper (Eqs. 22-24). *)
Definition e_i : point := (1, 0, 0).
Definition e_j : point := (0, 1, 0).
Definition e_k : point := (0, 0, 1).

Lemma point_eq (a b : point) :
  px a = px b -> py a = py b -> pz a = pz b -> a = b.
Proof.
  destruct a as [[a1 a2] a3], b as [[b1 b2] b3]; unfold px, py, pz; simpl.
  intros -> -> ->; reflexivity.
Qed.

(** ** The clocking angle (Eqs. 22-24)

    The normal of the plane through the line of motion and the point is
    [n = k x p = (-y, x, 0)] (Eq. 22); the clocking angle [theta] is the
    four-quadrant angle of [(n.i, n.j)] (Eq. 23).  We represent [theta] by
    the point [(cos theta, sin theta)] of the unit circle, so that no
    arctangent is needed: [clock p = (-y, x) / sqrt (x^2 + y^2)]. *)

Definition rho2 (p : point) : R := px p * px p + py p * py p.
Definition rho (p : point) : R := sqrt (rho2 p).

(** The pair [(n.i, n.j)] with [n = k x p] (Eqs. 22-23). *)
Definition normal_pair (p : point) : R * R := (- py p, px p).

Definition clock (p : point) : R * R := (- py p / rho p, px p / rho p).

(** A point is off the line of motion (the z axis) when [(x, y) <> (0, 0)]. *)
Definition off_line (p : point) : Prop := (px p, py p) <> (0, 0).

Lemma off_line_rho2 (p : point) : off_line p <-> 0 < rho2 p.
Proof.
  unfold off_line, rho2; split.
  - intro H. destruct (Req_dec (px p) 0) as [Hx|Hx];
      destruct (Req_dec (py p) 0) as [Hy|Hy].
    + exfalso; apply H; rewrite Hx, Hy; reflexivity.
    + nra.
    + nra.
    + nra.
  - intros H E. injection E as Ex Ey. rewrite Ex, Ey in H. lra.
Qed.

Lemma rho_pos (p : point) : off_line p -> 0 < rho p.
Proof.
  intro H; apply off_line_rho2 in H; unfold rho; apply sqrt_lt_R0; exact H.
Qed.

(** [rho] of a point whose [(x, y)] is scaled by [s > 0]. *)
Lemma rho_scale (s x y : R) :
  0 < s -> sqrt (s * x * (s * x) + s * y * (s * y)) = s * sqrt (x * x + y * y).
Proof.
  intro Hs.
  replace (s * x * (s * x) + s * y * (s * y)) with ((s * s) * (x * x + y * y)) by ring.
  rewrite sqrt_mult_alt by nra.
  rewrite sqrt_square by lra.
  reflexivity.
Qed.

(** The clocking angle does not change when [(x, y)] is scaled by [s > 0]:
    the key step of Eqs. 24-26. *)
Lemma clock_scale_xy (p q : point) (s : R) :
  0 < s -> off_line p -> px q = s * px p -> py q = s * py p -> clock q = clock p.
Proof.
  intros Hs Hp Hx Hy.
  pose proof (rho_pos p Hp) as Hr.
  assert (Hrq : rho q = s * rho p).
  { unfold rho, rho2. rewrite Hx, Hy. apply rho_scale; exact Hs. }
  unfold clock. rewrite Hrq, Hx, Hy. f_equal; field; lra.
Qed.

(** [clock p] lies on the unit circle, and it is the unit vector of the
    normal pair [(n.i, n.j)] (positive multiple, hence the same quadrant). *)
Definition on_circle (c : R * R) : Prop := fst c * fst c + snd c * snd c = 1.

Lemma clock_on_circle (p : point) : off_line p -> on_circle (clock p).
Proof.
  intro Hp. pose proof (rho_pos p Hp) as Hr.
  assert (Hsq : rho p * rho p = rho2 p).
  { unfold rho; apply sqrt_sqrt. apply Rlt_le, off_line_rho2, Hp. }
  unfold on_circle, clock; simpl.
  unfold rho2 in Hsq.
  replace (- py p / rho p * (- py p / rho p) + px p / rho p * (px p / rho p))
    with ((px p * px p + py p * py p) / (rho p * rho p)) by (field; lra).
  rewrite Hsq. pose proof (proj1 (off_line_rho2 p) Hp) as H2. unfold rho2 in H2.
  field. lra.
Qed.

Lemma clock_normal_pair (p : point) :
  fst (clock p) = fst (normal_pair p) / rho p /\ snd (clock p) = snd (normal_pair p) / rho p.
Proof. unfold clock, normal_pair; simpl; split; reflexivity. Qed.

(** Eq. 24: [tan theta = sin theta / cos theta = -x / y]. *)
Lemma clock_tan (p : point) :
  off_line p -> py p <> 0 -> snd (clock p) / fst (clock p) = - px p / py p.
Proof.
  intros Hp Hy. pose proof (rho_pos p Hp).
  unfold clock; simpl. field. lra.
Qed.
