# The long tests (ctest label "long"): sweeps, campaigns and cold starts that take over 5 s
# each. `./scripts/test.sh` (the README's test command) skips them; `./scripts/test.sh --all`
# and CI run them. Included by ctest after the discovered GoogleTest cases (TEST_INCLUDE_FILES),
# so the names below exist when it runs.
foreach(name
    ContinuationTest.StrokeWithRotationAgreesWithIndependentColdStarts
    ContinuationTest.FollowsAnElasticaBranchThroughAFold
    SweepTest.SymmetricFamilyCoversTheGridAndComesOutSymmetric
    BoxSearchTest.RotationWithTheBoxFromAColdStart
    BoxSweepTest.RotationSweepWithTheBoxCoversTheGridWithStructureEvents
    BoxSweepTest.GridValuesNextToTheLoopBranchsEndAreReachedAlongIt
    Families/BoxFamilyTest.AtOrBelowTheInteriorPointTranscription/DisplacedRotation
    Families/BoxFamilyTest.AtOrBelowTheInteriorPointTranscription/FixedLegAngle
    Families/BoxFamilyTest.AtOrBelowTheInteriorPointTranscription/FixedLegAngles
    Families/BoxFamilyTest.AtOrBelowTheInteriorPointTranscription/CornerStroke
    Families/BoxFamilyTest.AtOrBelowTheInteriorPointTranscription/PerimeterStroke
    Families/BoxFamilyTest.AtOrBelowTheInteriorPointTranscription/OpenLegs
    Families/BoxFamilyTest.AtOrBelowTheInteriorPointTranscription/OpenEndOnAFace
    GlobalSearchSymmetryTest.RotatedAndMirroredTargetsGiveTheSameEnergy
    GlobalSearchFarTargetTest.FourTimesTheElasticaDistanceConvergesWithDefaults
    SecondOrderTest.FixedEndpointVerdictChangesAtTheConjugateTime
    SecondOrderTest.ReferenceExtremalsAreMinimaAndTheDirectMethodAgrees
    SecondOrderTest.SaddleExtremalsOfTwoFamiliesAreNotMinima
    SecondOrderTest.SymmetryDirectionsAreQuotientedOnStrokeTargets
    SecondOrderTest.ReducedHessianOfTheDirectTranscriptionAgreesWithTheVerdicts
    SecondOrderTest.ReducedHessianChangesSignAtTheConjugateTime
    BoxSecondOrderTest.VerdictsAgreeWithTheTranscriptionOnItsActiveSet
    AtlasTest.RotationReducedMapEqualsTheUnreducedGridAndColdStarts
    AtlasTest.FixedHeadingMapIsMirrorSymmetricAndNotAboveColdStarts
    AtlasTest.ResumedRunEqualsAnUninterruptedOne
    AtlasTest.TwoThreadsGiveTheMapOfOne
    AtlasTest.BoxMapIsNotAboveColdBoxSearches)
  set_tests_properties(${name} PROPERTIES LABELS long)
endforeach()

# Tests that take over a minute each under AddressSanitizer + UndefinedBehaviorSanitizer
# (25-40x their Release time: Eigen at -O1 with its assertions, flows at rtol 1e-13). The
# sanitizer job (scripts/sanitizer-tests.sh) leaves them out to keep CI within its budget; the
# Release suite runs them. What each one exercises also runs under the sanitizers in a
# shorter test (listed after it).
foreach(name
    BoxStructureTest.MultiArcJacobianMatchesFiniteDifferences   # MultiArcSolveFromTheInteriorPointSolution
    GlobalSearchTest.RowsDIJWithinThePaperValuesInsideTheBox    # BoxSearchTest.OptimaInsideTheBoxSkipTheBoxStage
    ContinuationTest.RowAPositionSweepIsSmoothAndConverged      # ContinuationTest.*, SweepCliTest.*
    GlobalSearchTest.RotationOnlyMatchesClosedForm              # GlobalSearchTest.RowAMatchesPeers
    BoxSecondOrderTest.SecondVariationMatchesEnergiesOfReSolvedMultiArcProblems  # ConstructedMultiArcTest.ShortExtremalIntoAFace*
    BoxSecondOrderTest.HeldEndsGiveTheVerdictOfTheSameEndsFixedByTheBoundaryConditions  # the same
    GlobalSearchTest.SameSeedSameResultAndDistinctList          # GlobalSearchTest.MirrorImagesAreTheSameExtremal
    Families/GlobalSearchFamilyTest.AgreesWithExtrapolatedDirectMethod/Family3           # Family0-5
    BoundaryConditionFamilies/FamilyTest.ConvergesAtTwoResolutionsToTheSameExtremal/Family3)  # Family0-5
  set_tests_properties(${name} PROPERTIES LABELS slow_under_sanitizers)
endforeach()
