(** * Viewpoints: three fixed viewpoints (Eq. 21, Sec. III.C)

    Item 3 of the development: Sec. III.C of McKee, Derksen and Christian
    (JGCD 2022).  A function of one point [p] that can be computed from the
    bearing of [p] seen from a viewpoint [c] is constant along the rays from
    [c]: [f (c + t (p - c)) = f p] for [t > 0] (the flow of the derivation
    [D_i] of Eq. 21 is exactly this scaling about [c]).

    Note on the statement.  Rays are half-lines, and a ray from a viewpoint
    never crosses the plane through the three viewpoints; so for three
    viewpoints that are not colinear the fibre statement is: such a function
    is constant on each of the two open half-spaces bounded by that plane
    ([viewpoints_noncolinear]), and it need not be constant across the plane
    ([viewpoints_two_sides] is a formal counterexample).  If [f] is constant
    along whole lines of sight ([t <> 0], as the paper's rational functions
    are), it is constant on all points off the plane
    ([viewpoints_noncolinear_lines]).  The chain used has five ray steps,
    not three: one from [q] to reach the right height, then two pairs
    ([q] and [q'], [q] and [q'']) that translate parallel to the plane;
    three steps in the order [q], [q'], [q''] do not always suffice
    ([three_ordered_steps_not_enough]). *)

From Coq Require Import Reals Lra Psatz List.
From ViewInv Require Import Common Invariant.
Open Scope R_scope.

(** The point at ratio [t] on the ray from [c] through [x]. *)
Definition hom (c : point) (t : R) (x : point) : point := vadd c (vscale t (vsub x c)).

Definition det (a b c : point) : R := dot (cross a b) c.

Section ThreeViewpoints.

Variables q q' q'' : point.

(** The normal of the plane through the three viewpoints. *)
Definition normal : point := cross (vsub q' q) (vsub q'' q).

Definition noncolinear : Prop := 0 < dot normal normal.

(** Signed height above the plane through the viewpoints (times [|n|]);
    a point is generic when it is off that plane. *)
Definition height (x : point) : R := dot normal (vsub x q).

Definition constant_along_rays {A : Type} (f : point -> A) (c : point) : Prop :=
  forall x t, height x <> 0 -> 0 < t -> f (hom c t x) = f x.

Definition constant_along_lines {A : Type} (f : point -> A) (c : point) : Prop :=
  forall x t, height x <> 0 -> t <> 0 -> f (hom c t x) = f x.

Lemma height_q : height q = 0.
Proof.
  unfold height, normal. destruct q as [[? ?] ?], q' as [[? ?] ?], q'' as [[? ?] ?].
  unfold dot, cross, vsub, px, py, pz; simpl; ring.
Qed.

Lemma height_q' : height q' = 0.
Proof.
  unfold height, normal. destruct q as [[? ?] ?], q' as [[? ?] ?], q'' as [[? ?] ?].
  unfold dot, cross, vsub, px, py, pz; simpl; ring.
Qed.

Lemma height_q'' : height q'' = 0.
Proof.
  unfold height, normal. destruct q as [[? ?] ?], q' as [[? ?] ?], q'' as [[? ?] ?].
  unfold dot, cross, vsub, px, py, pz; simpl; ring.
Qed.

Lemma height_hom (c x : point) (t : R) :
  height (hom c t x) = height c + t * (height x - height c).
Proof.
  unfold height, hom. destruct normal as [[? ?] ?], c as [[? ?] ?], x as [[? ?] ?], q as [[? ?] ?].
  unfold dot, vadd, vscale, vsub, px, py, pz; simpl; ring.
Qed.

Lemma height_translate (x c c' : point) (a : R) :
  height c = 0 -> height c' = 0 -> height (vadd x (vscale a (vsub c' c))) = height x.
Proof.
  intros Hc Hc'.
  assert (E : height (vadd x (vscale a (vsub c' c))) = height x + a * (height c' - height c)).
  { unfold height.
    destruct normal as [[? ?] ?], c as [[? ?] ?], c' as [[? ?] ?], x as [[? ?] ?], q as [[? ?] ?].
    unfold dot, vadd, vscale, vsub, px, py, pz; simpl; ring. }
  rewrite E, Hc, Hc'. ring.
Qed.

(** Two ray steps, from [c] and then from [c'], translate by any multiple
    of [c' - c]. *)
Lemma translate_along {A : Type} (f : point -> A) (c c' : point) (a : R) (x : point) :
  height c = 0 -> height c' = 0 -> constant_along_rays f c -> constant_along_rays f c' ->
  height x <> 0 -> f (vadd x (vscale a (vsub c' c))) = f x.
Proof.
  intros Hc Hc' Hf Hf' Hx.
  destruct (Rlt_dec a 1) as [Ha | Ha].
  - set (t := 1 / (1 - a)).
    assert (Ht : 0 < t) by (unfold t; apply Rdiv_lt_0_compat; lra).
    assert (E : vadd x (vscale a (vsub c' c)) = hom c' (1 / t) (hom c t x)).
    { unfold t, hom. destruct c as [[? ?] ?], c' as [[? ?] ?], x as [[? ?] ?].
      apply point_eq; unfold vadd, vscale, vsub, px, py, pz; simpl; field; lra. }
    assert (Hy : height (hom c t x) <> 0).
    { rewrite height_hom, Hc. intro H0. apply Hx. nra. }
    rewrite E, Hf'; [apply Hf | exact Hy | apply Rdiv_lt_0_compat]; lra.
  - set (t := 1 / (1 + a)).
    assert (Ht : 0 < t) by (unfold t; apply Rdiv_lt_0_compat; lra).
    assert (E : vadd x (vscale a (vsub c' c)) = hom c (1 / t) (hom c' t x)).
    { unfold t, hom. destruct c as [[? ?] ?], c' as [[? ?] ?], x as [[? ?] ?].
      apply point_eq; unfold vadd, vscale, vsub, px, py, pz; simpl; field; lra. }
    assert (Hy : height (hom c' t x) <> 0).
    { rewrite height_hom, Hc'. intro H0. apply Hx. nra. }
    rewrite E, Hf; [apply Hf' | exact Hy | apply Rdiv_lt_0_compat]; lra.
Qed.

(** A vector [v] in the basis [u], [w], [n = u x w]. *)
Lemma decomposition (u w v n : point) :
  n = cross u w ->
  vscale (dot n n) v = vadd (vadd (vscale (det v w n) u) (vscale (det u v n) w)) (vscale (dot v n) n).
Proof.
  intros ->. destruct u as [[? ?] ?], w as [[? ?] ?], v as [[? ?] ?].
  apply point_eq; unfold det, dot, cross, vadd, vscale, px, py, pz; simpl; ring.
Qed.

(** A vector orthogonal to [n = u x w <> 0] is a combination of [u], [w]. *)
Lemma in_plane (u w v n : point) :
  n = cross u w -> dot v n = 0 -> 0 < dot n n ->
  v = vadd (vscale (det v w n / dot n n) u) (vscale (det u v n / dot n n) w).
Proof.
  intros En Hv Hn. pose proof (decomposition u w v n En) as D. rewrite Hv in D.
  set (N := dot n n) in *. set (al := det v w n) in *. set (be := det u v n) in *.
  clearbody N al be.
  apply point_eq.
  - apply (f_equal px) in D. unfold vscale, vadd, px in D |- *; simpl in *.
    apply Rmult_eq_reg_l with N; [| lra]. rewrite D. field. lra.
  - apply (f_equal py) in D. unfold vscale, vadd, py in D |- *; simpl in *.
    apply Rmult_eq_reg_l with N; [| lra]. rewrite D. field. lra.
  - apply (f_equal pz) in D. unfold vscale, vadd, pz in D |- *; simpl in *.
    apply Rmult_eq_reg_l with N; [| lra]. rewrite D. field. lra.
Qed.

(** Sec. III.C, viewpoints not colinear: a function of one point constant
    along the rays of the three viewpoints is constant on each open
    half-space bounded by their plane (explicit chain of five ray steps). *)
Theorem viewpoints_noncolinear {A : Type} (f : point -> A) :
  noncolinear ->
  constant_along_rays f q -> constant_along_rays f q' -> constant_along_rays f q'' ->
  forall a b, 0 < height a * height b -> f a = f b.
Proof.
  intros Hn Hf Hf' Hf'' a b Hab.
  assert (Ha : height a <> 0) by (intro E; rewrite E in Hab; lra).
  assert (Hb : height b <> 0) by (intro E; rewrite E in Hab; lra).
  set (t := height b / height a).
  assert (Ht : 0 < t).
  { unfold t. replace (height b / height a) with (height a * height b / (height a * height a))
      by (field; exact Ha).
    apply Rdiv_lt_0_compat; [exact Hab | nra]. }
  set (a1 := hom q t a).
  assert (Ha1 : height a1 = height b).
  { unfold a1. rewrite height_hom, height_q. unfold t. field. exact Ha. }
  assert (Hv : dot (vsub b a1) normal = 0).
  { revert Ha1. unfold height.
    destruct normal as [[? ?] ?], b as [[? ?] ?], a1 as [[? ?] ?], q as [[? ?] ?].
    unfold dot, vsub, px, py, pz; simpl. intro H. lra. }
  pose proof (in_plane (vsub q' q) (vsub q'' q) (vsub b a1) normal eq_refl Hv Hn) as Hc.
  set (al := det (vsub b a1) (vsub q'' q) normal / dot normal normal) in *.
  set (be := det (vsub q' q) (vsub b a1) normal / dot normal normal) in *.
  assert (Eb : b = vadd (vadd a1 (vscale al (vsub q' q))) (vscale be (vsub q'' q))).
  { clearbody al be. revert Hc.
    destruct b as [[? ?] ?], a1 as [[? ?] ?], q as [[? ?] ?], q' as [[? ?] ?], q'' as [[? ?] ?].
    unfold vadd, vscale, vsub, px, py, pz; simpl. intro Hc. injection Hc as C1 C2 C3.
    apply point_eq; unfold px, py, pz; simpl; lra. }
  assert (Hh1 : height a1 <> 0) by (rewrite Ha1; exact Hb).
  assert (Hh2 : height (vadd a1 (vscale al (vsub q' q))) <> 0).
  { rewrite height_translate by (apply height_q || apply height_q'). exact Hh1. }
  rewrite Eb.
  rewrite (translate_along f q q'' be) by (try apply height_q; try apply height_q''; assumption).
  rewrite (translate_along f q q' al) by (try apply height_q; try apply height_q'; assumption).
  unfold a1. rewrite Hf by assumption. reflexivity.
Qed.

(** The half-space statement is sharp: the side of the plane is a function
    constant along every ray of every viewpoint in the plane, and it takes
    two values on points off the plane. *)
Definition side (x : point) : R := if Rlt_dec 0 (height x) then 1 else 0.

Theorem viewpoints_two_sides :
  noncolinear ->
  constant_along_rays side q /\ constant_along_rays side q' /\ constant_along_rays side q''
  /\ height (vadd q normal) <> 0 /\ height (vsub q normal) <> 0
  /\ side (vadd q normal) <> side (vsub q normal).
Proof.
  intro Hn.
  assert (Hray : forall c, height c = 0 -> constant_along_rays side c).
  { intros c Hc x t Hx Ht. unfold side. rewrite height_hom, Hc.
    destruct (Rlt_dec 0 (height x)) as [H1 | H1];
      destruct (Rlt_dec 0 (0 + t * (height x - 0))) as [H2 | H2];
      try reflexivity; exfalso; nra. }
  assert (Hup : height (vadd q normal) = dot normal normal).
  { unfold height. destruct normal as [[? ?] ?], q as [[? ?] ?].
    unfold dot, vadd, vsub, px, py, pz; simpl; ring. }
  assert (Hdown : height (vsub q normal) = - dot normal normal).
  { unfold height. destruct normal as [[? ?] ?], q as [[? ?] ?].
    unfold dot, vadd, vsub, px, py, pz; simpl; ring. }
  unfold noncolinear in Hn.
  repeat split.
  - apply Hray, height_q.
  - apply Hray, height_q'.
  - apply Hray, height_q''.
  - rewrite Hup; lra.
  - rewrite Hdown; lra.
  - unfold side. rewrite Hup, Hdown.
    destruct (Rlt_dec 0 (dot normal normal)); destruct (Rlt_dec 0 (- dot normal normal));
      try lra.
Qed.

(** With whole lines of sight ([t <> 0]), a function constant along the
    lines of three non-colinear viewpoints is constant on all points off
    their plane: one step through [q] with [t = -1] changes side. *)
Theorem viewpoints_noncolinear_lines {A : Type} (f : point -> A) :
  noncolinear ->
  constant_along_lines f q -> constant_along_lines f q' -> constant_along_lines f q'' ->
  forall a b, height a <> 0 -> height b <> 0 -> f a = f b.
Proof.
  intros Hn Hf Hf' Hf'' a b Ha Hb.
  assert (Hr : forall c, constant_along_lines f c -> constant_along_rays f c).
  { intros c H x t Hx Ht. apply H; [exact Hx | lra]. }
  pose proof (viewpoints_noncolinear f Hn (Hr q Hf) (Hr q' Hf') (Hr q'' Hf'')) as Hhalf.
  destruct (Rlt_dec 0 (height a * height b)) as [Hs | Hs].
  - apply Hhalf; exact Hs.
  - assert (Hm : height (hom q (-1) a) = - height a) by (rewrite height_hom, height_q; ring).
    rewrite <- (Hf a (-1)) by (auto || lra).
    apply Hhalf. rewrite Hm.
    assert (height a * height b <> 0) by (apply Rmult_integral_contrapositive; split; assumption).
    lra.
Qed.

(** ** A function of all d points (Sec. III.C for d-tuples)

    The paper's Sec. III.C is about a function of the whole catalog of [d]
    points.  A measurement from viewpoint [c] gives the [d] rays from [c],
    so a function [F] of [d]-tuples computed from it is unchanged when each
    point moves along its own ray from [c] (each with its own ratio).  The
    statements below hold for every [d] (lists, induction), and reduce to
    the one-point theorems by moving one point at a time. *)

Definition off_plane (X : list point) : Prop := Forall (fun x => height x <> 0) X.

(** [F] is unchanged when each point [x] moves to [hom c t x] with a ratio
    [t] allowed by [ok]: [0 < t] for rays, [t <> 0] for whole lines. *)
Definition constant_along_d {A : Type} (ok : R -> Prop) (F : list point -> A) (c : point) : Prop :=
  forall X Y, off_plane X -> Forall2 (fun x y => exists t, ok t /\ y = hom c t x) X Y -> F Y = F X.

Definition constant_along_rays_d {A : Type} (F : list point -> A) (c : point) : Prop :=
  constant_along_d (fun t => 0 < t) F c.

Definition constant_along_lines_d {A : Type} (F : list point -> A) (c : point) : Prop :=
  constant_along_d (fun t => t <> 0) F c.

Lemma hom_1 (c x : point) : hom c 1 x = x.
Proof.
  destruct c as [[? ?] ?], x as [[? ?] ?].
  apply point_eq; unfold hom, vadd, vscale, vsub, px, py, pz; simpl; ring.
Qed.

Lemma rays_refl (c : point) (X : list point) (P : R -> Prop) :
  P 1 -> Forall2 (fun x y => exists t, P t /\ y = hom c t x) X X.
Proof.
  intro H1. induction X as [| x X IH]; constructor; [| exact IH].
  exists 1. split; [exact H1 | symmetry; apply hom_1].
Qed.

(** Moving the head point, the others fixed. *)
Lemma head_along {A : Type} (ok : R -> Prop) (F : list point -> A) (c : point) (X : list point) :
  ok 1 -> off_plane X -> constant_along_d ok F c ->
  forall x t, height x <> 0 -> ok t -> F (hom c t x :: X) = F (x :: X).
Proof.
  intros H1 HX HF x t Hx Ht. apply HF.
  - constructor; assumption.
  - constructor; [exists t; split; [exact Ht | reflexivity] | apply rays_refl; exact H1].
Qed.

(** Moving the tail, the head point fixed. *)
Lemma tail_along {A : Type} (ok : R -> Prop) (F : list point -> A) (c b : point) :
  ok 1 -> height b <> 0 -> constant_along_d ok F c -> constant_along_d ok (fun X => F (b :: X)) c.
Proof.
  intros H1 Hb HF X Y HX HXY. apply HF.
  - constructor; assumption.
  - constructor; [exists 1; split; [exact H1 | symmetry; apply hom_1] | exact HXY].
Qed.

(** Sec. III.C for d-tuples, viewpoints not colinear, rays: a function of
    [d] points constant along the rays of each of the three viewpoints
    takes equal values on two catalogs whose corresponding points are on
    the same side of the plane of the viewpoints (point by point). *)
Theorem viewpoints_noncolinear_d {A : Type} (F : list point -> A) :
  noncolinear ->
  constant_along_rays_d F q -> constant_along_rays_d F q' -> constant_along_rays_d F q'' ->
  forall X Y, Forall2 (fun a b => 0 < height a * height b) X Y -> F X = F Y.
Proof.
  intros Hn HF HF' HF'' X Y H. revert F HF HF' HF''.
  induction H as [| a b X Y Hab HXY IH]; intros F HF HF' HF''; [reflexivity |].
  assert (Hb : height b <> 0) by (intro E; rewrite E in Hab; lra).
  assert (HX : off_plane X).
  { clear IH. induction HXY as [| x y X0 Y0 Hxy _ IH0]; constructor; [| exact IH0].
    intro E; rewrite E in Hxy; lra. }
  transitivity (F (b :: X)).
  - apply (viewpoints_noncolinear (fun x => F (x :: X)) Hn);
      try (unfold constant_along_rays, constant_along_lines; intros x t; apply head_along);
      (assumption || lra).
  - apply (IH (fun Z => F (b :: Z))); apply tail_along; (assumption || lra).
Qed.

(** The same with whole lines of sight: constant on all catalogs whose
    points are all off the plane. *)
Theorem viewpoints_noncolinear_lines_d {A : Type} (F : list point -> A) :
  noncolinear ->
  constant_along_lines_d F q -> constant_along_lines_d F q' -> constant_along_lines_d F q'' ->
  forall X Y, length X = length Y -> off_plane X -> off_plane Y -> F X = F Y.
Proof.
  intros Hn HF HF' HF'' X. revert F HF HF' HF''.
  induction X as [| a X IH]; intros F HF HF' HF'' [| b Y] E HX HY; try discriminate; [reflexivity |].
  inversion HX as [| ? ? Ha HX']; inversion HY as [| ? ? Hb HY']; subst.
  transitivity (F (b :: X)).
  - apply (viewpoints_noncolinear_lines (fun x => F (x :: X)) Hn); try assumption;
      [exact (head_along (fun t => t <> 0) F q X R1_neq_R0 HX' HF)
      | exact (head_along (fun t => t <> 0) F q' X R1_neq_R0 HX' HF')
      | exact (head_along (fun t => t <> 0) F q'' X R1_neq_R0 HX' HF'')].
  - apply (IH (fun Z => F (b :: Z))); try apply tail_along; try (assumption || exact R1_neq_R0).
    simpl in E. lia.
Qed.

(** Sharpness for d-tuples: the sides of the [d] points are constant along
    every ray of every viewpoint in the plane, and they separate two
    catalogs of every length [d >= 1] that differ only in the side of their
    first point. *)
Theorem viewpoints_two_sides_d (X : list point) :
  noncolinear ->
  constant_along_rays_d (map side) q /\ constant_along_rays_d (map side) q'
  /\ constant_along_rays_d (map side) q''
  /\ map side (vadd q normal :: X) <> map side (vsub q normal :: X).
Proof.
  intro Hn. destruct (viewpoints_two_sides Hn) as (H1 & H2 & H3 & _ & _ & Hs).
  assert (Hd : forall c, constant_along_rays side c -> constant_along_rays_d (map side) c).
  { intros c Hc Z W HZ HZW. induction HZW as [| z w Z0 W0 (t & Ht & ->) _ IH]; [reflexivity |].
    inversion HZ; subst. simpl. rewrite Hc, IH by assumption. reflexivity. }
  repeat split; try (apply Hd; assumption).
  intro E. injection E as E1. exact (Hs E1).
Qed.

End ThreeViewpoints.

(** Why five steps: one ray step from each viewpoint in the order [q],
    [q'], [q''] does not join every pair of points on the same side.  With
    [q = 0], [q' = i], [q'' = j], no ratios [t1, t2, t3 > 0] take
    [a = (0, 10, 2)] to [b = (0, 10, 1)]. *)
Theorem three_ordered_steps_not_enough :
  ~ exists t1 t2 t3, 0 < t1 /\ 0 < t2 /\ 0 < t3
      /\ hom e_j t3 (hom e_i t2 (hom (0, 0, 0) t1 (0, 10, 2))) = (0, 10, 1).
Proof.
  intros (t1 & t2 & t3 & H1 & H2 & H3 & E).
  unfold hom, vadd, vscale, vsub, e_i, e_j, px, py, pz in E; simpl in E.
  injection E as Ex Ey Ez.
  assert (Ht2 : t2 = 1).
  { assert (Hm : t3 * (1 - t2) = 0) by lra.
    apply Rmult_integral in Hm. destruct Hm; lra. }
  subst t2. nra.
Qed.

(** Sec. III.C, colinear viewpoints: for viewpoints on a line through [c]
    along [e3] ([(e1, e2, e3)] orthonormal), the clocking angle about that
    line (Eq. 24 in the line's frame) is kept along every ray of every one
    of them, so it is a non-trivial invariant of all three views. *)
Theorem viewpoints_colinear (e1 e2 e3 c : point) (r t : R) (x : point) :
  orthonormal e1 e2 e3 -> 0 < t -> off_line (catalog_in_frame e1 e2 e3 c x) ->
  clock (catalog_in_frame e1 e2 e3 c (hom (vadd c (vscale r e3)) t x))
  = clock (catalog_in_frame e1 e2 e3 c x).
Proof.
  intros (H11 & H22 & H33 & H12 & H13 & H23) Ht Hx.
  assert (E : forall e, dot e (vsub (hom (vadd c (vscale r e3)) t x) c)
                       = t * dot e (vsub x c) + (1 - t) * r * dot e e3).
  { intro e. destruct e as [[? ?] ?], e3 as [[? ?] ?], c as [[? ?] ?], x as [[? ?] ?].
    unfold hom, dot, vadd, vscale, vsub, px, py, pz; simpl; ring. }
  apply clock_scale_xy with (s := t); [exact Ht | exact Hx | |];
    unfold catalog_in_frame, in_frame, px, py; simpl; rewrite E.
  - rewrite H13. ring.
  - rewrite H23. ring.
Qed.

(** Sec. III.C for d-tuples, colinear viewpoints: the [d] clocking angles
    about the line are kept when each point moves along its own ray from any
    one viewpoint on the line. *)
Theorem viewpoints_colinear_d (e1 e2 e3 c : point) (r : R) (X Y : list point) :
  orthonormal e1 e2 e3 ->
  Forall (fun x => off_line (catalog_in_frame e1 e2 e3 c x)) X ->
  Forall2 (fun x y => exists t, 0 < t /\ y = hom (vadd c (vscale r e3)) t x) X Y ->
  map (fun y => clock (catalog_in_frame e1 e2 e3 c y)) Y
  = map (fun x => clock (catalog_in_frame e1 e2 e3 c x)) X.
Proof.
  intros Ho HX H. induction H as [| x y X Y (t & Ht & ->) _ IH]; [reflexivity |].
  inversion HX; subst. simpl. rewrite viewpoints_colinear, IH by assumption. reflexivity.
Qed.
