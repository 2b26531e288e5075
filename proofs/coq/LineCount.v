(** * LineCount: exactly d view invariants for line motion, for every d

    Item 2 of the development: Eq. 20 and Sec. IV.C of McKee, Derksen and
    Christian (JGCD 2022), in the fibre sense.

    Note on the notion of invariant.  The paper counts invariants as the
    transcendence degree of the field of rational invariants, bounded
    through derivations (Eqs. 15-20); here a view invariant is any function
    of the catalog that takes equal values on catalogs giving equal bearing
    measurements, so the rational-function (differential) statement is what
    the computer-algebra certificates of [viewinv verify] check, and this
    fibre statement is what Coq checks.

    The measurement of point [p] from a camera of known attitude at [r k] on
    the z axis is its bearing [p - r k] up to a positive scale (a ray);
    two catalogs of [d] points give equal measurements when there are
    positions [r], [r'] at which every bearing of the one is a positive
    multiple of the corresponding bearing of the other.  Catalogs are lists,
    so every statement below holds for every number of points [d].

    Generic conditions: every point is off the line ([generic]); "in front"
    is the positive scale of each bearing ([same_ray]: the point is on the
    ray, not behind the camera).  The measurement is the bearing ray; the
    same statements for pixel measurements of a camera of fixed attitude,
    where "in front" also restricts the camera positions, are in
    [PixelCount].  This file identifies the classes of equal measurements
    (the orbit space); the count of independent invariants, the paper's
    [n = d], is [Count.exactly_d_independent]. *)

From Coq Require Import Reals Lra Psatz List.
From ViewInv Require Import Common.
Open Scope R_scope.

Definition catalog := list point.

(** Generic catalogs: every point is off the line of motion. *)
Definition generic (P : catalog) : Prop := Forall off_line P.

(** The bearing of [p] from the camera at [r k], before scaling (Eq. 4). *)
Definition meas (r : R) (p : point) : point := vsub p (vscale r e_k).

Definition same_ray (u w : point) : Prop := exists s, 0 < s /\ w = vscale s u.

(** Equal measurements: same rays at some positions [r], [r'] on the line. *)
Definition equal_meas (P P' : catalog) : Prop :=
  exists r r', Forall2 (fun p p' => same_ray (meas r p) (meas r' p')) P P'.

(** A view invariant of [d]-point catalogs, in the fibre sense. *)
Definition view_invariant {A : Type} (f : catalog -> A) : Prop :=
  forall P P', generic P -> generic P' -> equal_meas P P' -> f P = f P'.

(** The [d] clocking angles of a catalog (Eq. 24), each a point of the
    unit circle (see [Common.clock]). *)
Definition clocks (P : catalog) : list (R * R) := map clock P.

Lemma clocks_length (P : catalog) : length (clocks P) = length P.
Proof. apply map_length. Qed.

(** ** (a) The d clocking angles are view invariants *)

Lemma same_ray_clock (r r' : R) (p p' : point) :
  off_line p -> same_ray (meas r p) (meas r' p') -> clock p' = clock p.
Proof.
  intros Hp (s & Hs & E).
  apply clock_scale_xy with (s := s); auto.
  - apply (f_equal px) in E. revert E.
    unfold meas, vscale, vsub, e_k, px; simpl. intro E. lra.
  - apply (f_equal py) in E. revert E.
    unfold meas, vscale, vsub, e_k, py; simpl. intro E. lra.
Qed.

(** Eq. 24 and Sec. IV.C, for every d: the clocking angles are a view invariant. *)
Theorem clocks_view_invariant : view_invariant clocks.
Proof.
  intros P P' HP _ (r & r' & H).
  induction H as [| p p' P0 P0' Hpp' _ IH]; simpl; [reflexivity |].
  inversion HP as [| ? ? Hp HP0]; subst.
  rewrite (same_ray_clock r r' p p' Hp Hpp'), (IH HP0). reflexivity.
Qed.

(** ** (b) Every view invariant is a function of the d clocking angles

    The explicit chain.  If [p] and [p'] have the same clocking angle then
    [(x', y') = lam (x, y)] with [lam = rho p' / rho p > 0].  Step 1: with
    the camera at [D k] in both views, scale [p - D k] by [kappa > 0]; step
    2: with the camera at the origin in both views, scale the result by
    [lam / kappa].  With [kappa = lam D / (z' - lam z + lam D)] this lands
    on [p'], and [kappa > 0] once [D] is large; one [D] serves all the [d]
    points, so two equal-measurement steps connect the two catalogs.  The
    steps are written for a second camera at any [a] ([kap], [mid]; here
    [a = 0]), which [PixelCount] uses to keep every point in front. *)

Definition lam (p p' : point) : R := rho p' / rho p.

(** Step 1 about the camera at [D1 k], step 2 about the camera at [a k]. *)
Definition kap (a D1 : R) (p p' : point) : R :=
  lam p p' * (D1 - a) / (pz p' - a - lam p p' * pz p + lam p p' * D1).

Definition mid (a D1 : R) (p p' : point) : point :=
  (kap a D1 p p' * px p, kap a D1 p p' * py p, D1 + kap a D1 p p' * (pz p - D1)).

Definition kappa (D : R) (p p' : point) : R := kap 0 D p p'.

Definition middle (D : R) (p p' : point) : point := mid 0 D p p'.

Lemma lam_pos (p p' : point) : off_line p -> off_line p' -> 0 < lam p p'.
Proof.
  intros Hp Hp'. unfold lam. pose proof (rho_pos p Hp); pose proof (rho_pos p' Hp').
  apply Rdiv_lt_0_compat; assumption.
Qed.

Lemma clock_eq_xy (p p' : point) :
  off_line p -> off_line p' -> clock p = clock p' ->
  px p' = lam p p' * px p /\ py p' = lam p p' * py p.
Proof.
  intros Hp Hp' E. pose proof (rho_pos p Hp); pose proof (rho_pos p' Hp').
  unfold clock in E. injection E as Ey Ex.
  unfold lam. split.
  - apply (f_equal (fun a => a * rho p')) in Ex.
    replace (px p' / rho p' * rho p') with (px p') in Ex by (field; lra).
    rewrite <- Ex. field. lra.
  - apply (f_equal (fun a => - a * rho p')) in Ey.
    replace (- (- py p' / rho p') * rho p') with (py p') in Ey by (field; lra).
    rewrite <- Ey. field. lra.
Qed.

(** The condition on [D] for one pair of points. *)
Definition big_enough (D : R) (p p' : point) : Prop :=
  0 < pz p' - lam p p' * pz p + lam p p' * D.

Lemma big_enough_eventually (p p' : point) :
  off_line p -> off_line p' -> exists D0, forall D, D0 < D -> big_enough D p p'.
Proof.
  intros Hp Hp'. pose proof (lam_pos p p' Hp Hp') as Hl.
  exists ((lam p p' * pz p - pz p') / lam p p').
  intros D HD. unfold big_enough.
  apply (Rmult_lt_compat_l (lam p p')) in HD; [| exact Hl].
  replace (lam p p' * ((lam p p' * pz p - pz p') / lam p p'))
    with (lam p p' * pz p - pz p') in HD by (field; lra).
  lra.
Qed.

(** Pairs of generic points with equal clocking angles. *)
Definition matched (p p' : point) : Prop := off_line p /\ off_line p' /\ clock p = clock p'.

Lemma matched_of_clocks (P P' : catalog) :
  generic P -> generic P' -> clocks P = clocks P' -> Forall2 matched P P'.
Proof.
  revert P'. induction P as [| p P IH]; intros [| p' P'] HP HP' E; simpl in E;
    try discriminate; [constructor |].
  injection E as E1 E2 E3.
  assert (Hc : clock p = clock p') by (unfold clock; rewrite E1, E2; reflexivity).
  inversion HP; inversion HP'; subst.
  constructor; [repeat split; assumption |]. apply IH; assumption.
Qed.

(** A condition that holds for all large [D], pair by pair, holds for all
    large [D] on every pair of two finite lists at once (induction on [d]). *)
Lemma eventually_forall2 (M : point -> point -> Prop) (Q : R -> point -> point -> Prop)
      (P P' : catalog) :
  (forall p p', M p p' -> exists D0, forall D, D0 < D -> Q D p p') ->
  Forall2 M P P' -> exists D0, forall D, D0 < D -> Forall2 (Q D) P P'.
Proof.
  intros HQ H. induction H as [| p p' P0 P0' Hm _ (D1 & H1)].
  - exists 0. intros; constructor.
  - destruct (HQ p p' Hm) as (D2 & H2).
    exists (Rmax D1 D2). intros D HD. constructor.
    + apply H2. apply Rle_lt_trans with (Rmax D1 D2); [apply Rmax_r | exact HD].
    + apply H1. apply Rle_lt_trans with (Rmax D1 D2); [apply Rmax_l | exact HD].
Qed.

(** One [D] large enough for every pair of a finite list. *)
Lemma big_enough_all (P P' : catalog) :
  Forall2 matched P P' -> exists D, 0 < D /\ Forall2 (big_enough D) P P'.
Proof.
  intro H. destruct (eventually_forall2 matched big_enough P P') as (D0 & HD0);
    [intros p p' (Hp & Hp' & _); apply big_enough_eventually; assumption | exact H |].
  exists (Rmax D0 0 + 1). split.
  - pose proof (Rmax_r D0 0). lra.
  - apply HD0. pose proof (Rmax_l D0 0). lra.
Qed.

(** The condition on the two cameras for one pair: [kap > 0]. *)
Definition good (a D1 : R) (p p' : point) : Prop :=
  0 < (D1 - a) * (pz p' - a - lam p p' * pz p + lam p p' * D1).

Lemma kap_pos (a D1 : R) (p p' : point) :
  off_line p -> off_line p' -> good a D1 p p' -> 0 < kap a D1 p p'.
Proof.
  intros Hp Hp' Hg. pose proof (lam_pos p p' Hp Hp') as Hl. unfold kap, good in *.
  set (N := pz p' - a - lam p p' * pz p + lam p p' * D1) in *.
  assert (HN : N <> 0) by (intro E; rewrite E in Hg; lra).
  replace (lam p p' * (D1 - a) / N) with (lam p p' * ((D1 - a) * N) / (N * N)) by (field; exact HN).
  apply Rdiv_lt_0_compat; nra.
Qed.

Lemma mid_off_line (a D1 : R) (p p' : point) :
  0 < kap a D1 p p' -> off_line p -> off_line (mid a D1 p p').
Proof.
  intros Hk Hp. apply off_line_rho2. apply off_line_rho2 in Hp.
  assert (Hrho : rho2 (mid a D1 p p') = (kap a D1 p p' * kap a D1 p p') * rho2 p).
  { unfold mid, rho2, px, py; simpl; ring. }
  rewrite Hrho. apply Rmult_lt_0_compat; [apply Rmult_lt_0_compat |]; assumption.
Qed.

Lemma mid_step1 (a D1 : R) (p p' : point) :
  0 < kap a D1 p p' -> same_ray (meas D1 p) (meas D1 (mid a D1 p p')).
Proof.
  intro Hk. exists (kap a D1 p p'). split; [exact Hk |].
  unfold meas, mid, vscale, vsub, e_k, px, py, pz; simpl. f_equal; [f_equal |]; ring.
Qed.

Lemma mid_step2 (a D1 : R) (p p' : point) :
  matched p p' -> good a D1 p p' -> same_ray (meas a (mid a D1 p p')) (meas a p').
Proof.
  intros (Hp & Hp' & Hc) Hg. pose proof (kap_pos a D1 p p' Hp Hp' Hg) as Hk.
  pose proof (lam_pos p p' Hp Hp') as Hl.
  destruct (clock_eq_xy p p' Hp Hp' Hc) as [Ex Ey].
  exists (lam p p' / kap a D1 p p'). split; [apply Rdiv_lt_0_compat; assumption |].
  assert (Hk' : kap a D1 p p' * (pz p' - a - lam p p' * pz p + lam p p' * D1)
                = lam p p' * (D1 - a)).
  { unfold kap. unfold good in Hg.
    assert (pz p' - a - lam p p' * pz p + lam p p' * D1 <> 0) by (intro E; rewrite E in Hg; lra).
    field. assumption. }
  unfold meas, mid.
  set (k := kap a D1 p p') in *. set (l := lam p p') in *. clearbody k l.
  destruct p as [[x y] z], p' as [[x' y'] z'].
  unfold vscale, vsub, e_k, px, py, pz in *; simpl in *.
  apply point_eq; unfold px, py, pz; simpl.
  - rewrite Ex. field. lra.
  - rewrite Ey. field. lra.
  - apply Rmult_eq_reg_l with k; [| lra].
    replace (k * (l / k * (D1 + k * (z - D1) - a * 1))) with (l * (D1 + k * (z - D1) - a))
      by (field; lra).
    lra.
Qed.

Lemma good_at_origin (D : R) (p p' : point) : 0 < D -> big_enough D p p' -> good 0 D p p'.
Proof.
  intros HD Hb. unfold good, big_enough in *.
  replace (pz p' - 0 - lam p p' * pz p + lam p p' * D) with (pz p' - lam p p' * pz p + lam p p' * D)
    by ring.
  nra.
Qed.

Lemma kappa_pos (D : R) (p p' : point) :
  0 < D -> off_line p -> off_line p' -> big_enough D p p' -> 0 < kappa D p p'.
Proof. intros HD Hp Hp' Hb. apply kap_pos; [exact Hp | exact Hp' | apply good_at_origin; assumption]. Qed.

Lemma middle_off_line (D : R) (p p' : point) :
  0 < kappa D p p' -> off_line p -> off_line (middle D p p').
Proof. apply mid_off_line. Qed.

Lemma step_scale_at_D (D : R) (p p' : point) :
  0 < kappa D p p' -> same_ray (meas D p) (meas D (middle D p p')).
Proof. apply mid_step1. Qed.

Lemma step_scale_at_origin (D : R) (p p' : point) :
  0 < D -> matched p p' -> big_enough D p p' ->
  same_ray (meas 0 (middle D p p')) (meas 0 p').
Proof. intros HD Hm Hb. apply mid_step2; [exact Hm | apply good_at_origin; assumption]. Qed.

(** The explicit two-step chain for every d. *)
Theorem clocks_chain (P P' : catalog) :
  generic P -> generic P' -> clocks P = clocks P' ->
  exists P1, generic P1 /\ equal_meas P P1 /\ equal_meas P1 P'.
Proof.
  intros HP HP' E.
  pose proof (matched_of_clocks P P' HP HP' E) as Hm.
  destruct (big_enough_all P P' Hm) as (D & HD & Hb).
  assert (Hmid : exists P1, generic P1
                 /\ Forall2 (fun p p1 => same_ray (meas D p) (meas D p1)) P P1
                 /\ Forall2 (fun p1 p' => same_ray (meas 0 p1) (meas 0 p')) P1 P').
  { clear HP HP' E. induction Hm as [| p p' P0 P0' Hpp' _ IH]; inversion Hb; subst.
    - exists nil. repeat split; constructor.
    - destruct (IH ltac:(assumption)) as (P1 & HG & G1 & G2).
      destruct Hpp' as (Hp & Hp' & Hc).
      assert (Hk : 0 < kappa D p p') by (apply kappa_pos; assumption).
      exists (middle D p p' :: P1). repeat split; constructor; auto.
      + apply middle_off_line; assumption.
      + apply step_scale_at_D; assumption.
      + apply step_scale_at_origin; [| repeat split |]; assumption. }
  destruct Hmid as (P1 & HG & H1 & H2).
  exists P1. split; [exact HG | split].
  - exists D, D. exact H1.
  - exists 0, 0. exact H2.
Qed.

(** A catalog with prescribed clocking angles: the point [(s, -c, 0)] has
    clocking angle [(c, s)] when [c^2 + s^2 = 1]. *)
Definition section (C : list (R * R)) : catalog := map (fun cs => (snd cs, - fst cs, 0)) C.

Lemma section_point (cs : R * R) :
  on_circle cs -> off_line (snd cs, - fst cs, 0) /\ clock (snd cs, - fst cs, 0) = cs.
Proof.
  destruct cs as [c s]; unfold on_circle; simpl; intro H.
  assert (Hr : rho (s, - c, 0) = 1).
  { unfold rho, rho2, px, py; simpl.
    replace (s * s + - c * - c) with 1 by lra. apply sqrt_1. }
  split.
  - apply off_line_rho2. unfold rho2, px, py; simpl. lra.
  - unfold clock. rewrite Hr. unfold px, py; simpl. f_equal; field.
Qed.

(** ** (c) The d clocking angles are independent

    Their range is the product of [d] unit circles, and every point of that
    product is reached by a generic catalog. *)

Theorem clocks_range (P : catalog) : generic P -> Forall on_circle (clocks P).
Proof.
  intro HP. induction HP as [| p P Hp _ IH]; simpl; constructor; auto.
  apply clock_on_circle; exact Hp.
Qed.

Theorem clocks_onto (C : list (R * R)) :
  Forall on_circle C -> generic (section C) /\ clocks (section C) = C.
Proof.
  intro HC. induction HC as [| cs C Hcs _ (IHg & IHc)]; simpl.
  - split; [constructor | reflexivity].
  - destruct (section_point cs Hcs) as [Ho Hc]. split.
    + constructor; assumption.
    + unfold clocks, section in *. simpl. rewrite Hc, IHc. reflexivity.
Qed.

(** No relation holds among the d angles: a property of [d]-tuples of
    angles that holds for the angles of every generic catalog of [d] points
    holds on the whole product of [d] circles. *)
Corollary clocks_no_relation (d : nat) (Rel : list (R * R) -> Prop) :
  (forall P, generic P -> length P = d -> Rel (clocks P)) ->
  forall C, Forall on_circle C -> length C = d -> Rel C.
Proof.
  intros H C HC Hd. destruct (clocks_onto C HC) as [Hg Hc].
  rewrite <- Hc. apply H; [exact Hg |]. unfold section. rewrite map_length. exact Hd.
Qed.

(** (b), as a factorisation: every view invariant [f] is [g] of the clocking
    angles, with [g] explicit ([f] evaluated at [section]). *)
Theorem view_invariant_factors {A : Type} (f : catalog -> A) :
  view_invariant f -> forall P, generic P -> f P = f (section (clocks P)).
Proof.
  intros Hf P HP.
  destruct (clocks_onto (clocks P) (clocks_range P HP)) as [Hg Hc].
  destruct (clocks_chain P (section (clocks P)) HP Hg (eq_sym Hc)) as (P1 & H1 & E1 & E2).
  transitivity (f P1); apply Hf; assumption.
Qed.

(** Eq. 20 with Sec. IV.C, in the fibre sense, for every [d]: the [d]
    clocking angles are view invariants (a); every view invariant of
    [d]-point catalogs is a function of them (b); and they take every value
    in the product of [d] circles, so none is a function of the others (c).
    Exactly [d] invariants. *)
Theorem exactly_d_invariants (d : nat) :
  view_invariant clocks
  /\ (forall P : catalog, length (clocks P) = length P)
  /\ (forall (A : Type) (f : catalog -> A), view_invariant f ->
        exists g : list (R * R) -> A, forall P, generic P -> f P = g (clocks P))
  /\ (forall C, Forall on_circle C -> length C = d ->
        exists P, generic P /\ length P = d /\ clocks P = C).
Proof.
  split; [exact clocks_view_invariant | split; [exact clocks_length | split]].
  - intros A f Hf. exists (fun C => f (section C)). apply view_invariant_factors; exact Hf.
  - intros C HC Hd. destruct (clocks_onto C HC) as [Hg Hc].
    exists (section C). split; [exact Hg | split; [| exact Hc]].
    unfold section. rewrite map_length. exact Hd.
Qed.
