(** * Bridge: rational functions of pixels are whole-line invariants

    The paper's invariants (Eqs. 24-27) are rational functions of the
    pixels.  A pixel [(u, v)] is [H l] divided by its third component, for
    the bearing [l] of the point; it exists where the point is not at
    infinity in the image ([pz (H l) <> 0], the point is off the camera's
    focal plane).  This file proves that a function of pixels, rational or
    not, does not see any non-zero scale of the bearing, positive or
    negative: it is constant along whole lines of sight, not only rays.  So
    the fibre theorems stated for whole lines of sight
    ([Viewpoints.viewpoints_noncolinear_lines_d]) and for rays
    ([LineCount], [Count]: a whole-line invariant is a ray invariant) apply
    to the paper's invariants wherever their pixels are defined. *)

From Coq Require Import Reals Lra Psatz List.
From ViewInv Require Import Common Invariant LineCount Viewpoints.
Open Scope R_scope.

(** The pixel (homogeneous, third component 1) of bearing [l] through [h]. *)
Definition pixel_of (h : mat) (l : point) : point :=
  vscale (1 / pz (mat_vec h l)) (mat_vec h l).

(** The point [x] is not at infinity for the camera at [c] with matrix [h]. *)
Definition finite (h : mat) (c x : point) : Prop := pz (mat_vec h (vsub x c)) <> 0.

(** [Invariant.pixel] is [pixel_of] of the bearing from the camera at [r k]. *)
Lemma pixel_is_pixel_of (h : mat) (r : R) (p : point) :
  pixel h r p = pixel_of h (vsub p (vscale r e_k)).
Proof. reflexivity. Qed.

Lemma mat_vec_scale (m : mat) (a : R) (u : point) : mat_vec m (vscale a u) = vscale a (mat_vec m u).
Proof.
  destruct m as [[m1 m2] m3], u as [[u1 u2] u3].
  destruct m1 as [[? ?] ?], m2 as [[? ?] ?], m3 as [[? ?] ?].
  apply point_eq; unfold mat_vec, vscale, row1, row2, row3, dot, px, py, pz; simpl; ring.
Qed.

(** The bridge for one point: a pixel is unchanged by any non-zero scale
    [s] of the bearing (the scale of Eq. 4 and its sign), and it stays
    defined. *)
Theorem pixel_scale_invariant (h : mat) (l : point) (s : R) :
  s <> 0 -> pz (mat_vec h l) <> 0 ->
  pz (mat_vec h (vscale s l)) <> 0 /\ pixel_of h (vscale s l) = pixel_of h l.
Proof.
  intros Hs Hz. unfold pixel_of. rewrite mat_vec_scale.
  destruct (mat_vec h l) as [[w1 w2] w3]. unfold pz in *; simpl in *.
  split; [apply Rmult_integral_contrapositive; split; assumption |].
  apply point_eq; unfold vscale, px, py, pz; simpl; field; split; assumption.
Qed.

(** The [d] pixels of a catalog from the camera at [c]. *)
Definition pixels (h : mat) (c : point) (X : list point) : list point :=
  map (fun x => pixel_of h (vsub x c)) X.

Lemma hom_bearing (c x : point) (t : R) : vsub (hom c t x) c = vscale t (vsub x c).
Proof.
  destruct c as [[? ?] ?], x as [[? ?] ?].
  apply point_eq; unfold hom, vadd, vscale, vsub, px, py, pz; simpl; ring.
Qed.

(** The bridge for [d] points, for every [d]: any function [F] of the [d]
    pixels from a camera at [c] (a rational function of them, as the
    paper's invariants are, in particular) takes the same value on two
    catalogs whose points are on the same lines of sight from [c], each
    with its own non-zero ratio, when no point of the first is at
    infinity (then no point of the second is). *)
Theorem pixel_function_whole_lines {A : Type} (F : list point -> A) (h : mat) (c : point)
    (X Y : list point) :
  Forall (finite h c) X -> Forall2 (fun x y => exists t, t <> 0 /\ y = hom c t x) X Y ->
  Forall (finite h c) Y /\ F (pixels h c Y) = F (pixels h c X).
Proof.
  intros HX H.
  assert (E : Forall (finite h c) Y /\ pixels h c Y = pixels h c X).
  { induction H as [| x y X Y (t & Ht & ->) _ IH]; [split; [constructor | reflexivity] |].
    inversion HX as [| ? ? Hx HX']; subst. destruct (IH HX') as [HY E].
    destruct (pixel_scale_invariant h (vsub x c) t Ht Hx) as [Hf Ep].
    split; [constructor; [unfold finite; rewrite hom_bearing; exact Hf | exact HY] |].
    simpl. rewrite hom_bearing, Ep. f_equal. exact E. }
  destruct E as [HY E]. split; [exact HY | rewrite E; reflexivity].
Qed.

(** The bridge to Sec. III.C for [d] points.  [I] is an invariant of the
    three viewpoints computed from pixels: for each viewpoint [c] and each
    catalog [X] off the plane there is a camera at [c] (a matrix [h], e.g.
    an attitude turned towards the points) in which no point of [X] is at
    infinity, and a formula [F] giving [I] from the pixels of every catalog
    whose points are finite in that camera.  Then [I] is constant along
    whole lines of sight from [c], and [viewpoints_noncolinear_lines_d]
    applies: [I] is constant on all catalogs of [d] points off the plane. *)
Definition from_pixels {A : Type} (I : list point -> A) (c : point) : Prop :=
  forall X, exists h F, Forall (finite h c) X
    /\ forall Z, Forall (finite h c) Z -> I Z = F (pixels h c Z).

Lemma from_pixels_lines {A : Type} (q q' q'' : point) (I : list point -> A) (c : point) :
  from_pixels I c -> constant_along_lines_d q q' q'' I c.
Proof.
  intros HI X Y _ HXY. destruct (HI X) as (h & F & HX & HF).
  destruct (pixel_function_whole_lines F h c X Y HX HXY) as [HY E].
  rewrite (HF Y HY), (HF X HX). exact E.
Qed.

Theorem pixel_invariant_three_viewpoints {A : Type} (q q' q'' : point) (I : list point -> A) :
  noncolinear q q' q'' -> from_pixels I q -> from_pixels I q' -> from_pixels I q'' ->
  forall X Y, length X = length Y -> off_plane q q' q'' X -> off_plane q q' q'' Y -> I X = I Y.
Proof.
  intros Hn H H' H''. apply viewpoints_noncolinear_lines_d; [exact Hn |..];
    apply from_pixels_lines; assumption.
Qed.

(** The bridge to the line of motion (known attitude: the same matrix [h]
    at every camera position [r k]).  A function [F] of the [d] pixels
    takes equal values on two catalogs that give the same lines of sight
    (each bearing a non-zero multiple of the other's) from positions [r]
    and [r'], in particular on catalogs with equal measurements
    ([LineCount.equal_meas]), wherever the pixels are defined. *)
Definition equal_lines (P P' : catalog) (r r' : R) : Prop :=
  Forall2 (fun p p' => exists s, s <> 0 /\ meas r' p' = vscale s (meas r p)) P P'.

Lemma equal_meas_lines (P P' : catalog) :
  equal_meas P P' -> exists r r', equal_lines P P' r r'.
Proof.
  intros (r & r' & H). exists r, r'. unfold equal_lines.
  induction H as [| p p' P P' (s & Hs & E) _ IH]; constructor; [| exact IH].
  exists s. split; [lra | exact E].
Qed.

Theorem pixel_function_line {A : Type} (F : list point -> A) (h : mat) (P P' : catalog) (r r' : R) :
  equal_lines P P' r r' -> Forall (finite h (vscale r e_k)) P ->
  F (pixels h (vscale r' e_k) P') = F (pixels h (vscale r e_k) P).
Proof.
  intros H HP. f_equal.
  induction H as [| p p' P P' (s & Hs & E) _ IH]; [reflexivity |].
  inversion HP as [| ? ? Hp HP']; subst. simpl. f_equal; [| apply IH; exact HP'].
  change (vsub p' (vscale r' e_k)) with (meas r' p'). rewrite E.
  apply pixel_scale_invariant; [exact Hs | exact Hp].
Qed.
